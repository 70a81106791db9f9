import numpy as np
import pytest


def vertex_set_index(simplices):
    """Map frozenset of vertices -> simplex index."""
    return {frozenset(map(int, s)): i for i, s in enumerate(simplices)}


@pytest.fixture(params=[(0, 60), (1, 300), (2, 1500)], ids=["n60", "n300", "n1500"])
def general_points(request):
    seed, n = request.param
    rng = np.random.default_rng(seed)
    return rng.random((n, 3)) * [1.0, 2.0, 0.5] + [3.0, -1.0, 0.25]
