"""Degenerate and offset inputs: tetflip's result passes the exact certificate;
scipy (qhull, floating point) is shown where it is wrong."""

import numpy as np
import pytest

import tetflip

try:
    import scipy.spatial as scipy_spatial
except ImportError:  # pragma: no cover
    scipy_spatial = None


def grid(k, offset=0.0):
    g = np.stack(np.meshgrid(*[np.arange(float(k))] * 3, indexing="ij"), -1).reshape(-1, 3)
    return g + offset


def scipy_verdict(points):
    """'raises', 'invalid', 'non-delaunay' or 'ok' for scipy's result on `points`."""
    try:
        s = scipy_spatial.Delaunay(points)
    except Exception:
        return "raises"
    c = tetflip.certify(points, s.simplices)
    if not c.valid:
        return "invalid"
    return "ok" if c.delaunay else "non-delaunay"


def assert_certified(points, **kw):
    t = tetflip.triangulate(points, **kw)
    c = t.verify()
    assert c.valid and c.delaunay, c.errors
    assert c.n_vertices == len(np.unique(points, axis=0))
    d = tetflip.Delaunay(points)
    assert tetflip.certify(points, d.simplices)
    return t


CASES = {
    "grid6": grid(6),
    "grid6+1e6": grid(6, 1e6),
    "offset1e6": np.random.default_rng(1).random((200, 3)) + 1e6,
    "offset1e10": np.random.default_rng(2).random((200, 3)) + 1e10,
    "tiny-box": np.random.default_rng(3).random((200, 3)) * 1e-6 + 1.0,
}


@pytest.mark.parametrize("name", list(CASES))
def test_tetflip_certified(name):
    assert_certified(CASES[name])


@pytest.mark.parametrize("name", list(CASES))
def test_scipy_fails_where_tetflip_is_certified(name):
    if scipy_spatial is None:
        pytest.skip("scipy not installed")
    verdict = scipy_verdict(CASES[name])
    if verdict == "ok":
        pytest.skip(f"this scipy version handles {name} correctly")
    assert verdict in ("raises", "invalid", "non-delaunay")


def test_grid_counts_and_all_algorithms():
    g = grid(5)
    for alg in ["fast", "trsph1", "trsph2", "trsph3"]:
        t = assert_certified(g, algorithm=alg)
        assert t.nsimplex == t.stats.ntet
        vol = np.abs(np.linalg.det(t.points[t.simplices[:, 1:]] - t.points[t.simplices[:, :1]])).sum() / 6
        assert vol == pytest.approx(4.0**3)


def test_cospherical_and_coplanar_layers():
    rng = np.random.default_rng(4)
    cube = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
    assert_certified(cube)
    layers = np.vstack([np.c_[rng.random((40, 2)), np.full(40, z)] for z in (0.0, 0.5, 1.0)])
    assert_certified(layers)
    octa = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1], [0, 0, 0]], float)
    assert_certified(octa)


def test_duplicates_everywhere():
    g = grid(4)
    p = np.vstack([g, g[::3], g[:5]])
    t = assert_certified(p)
    assert t.stats.n_duplicates == len(g[::3]) + 5
    assert len(t.coplanar) == t.stats.n_duplicates
    assert set(t.coplanar[:, 0].tolist()) == set(range(len(g), len(p)))
    np.testing.assert_array_equal(t.points[t.coplanar[:, 0]], t.points[t.coplanar[:, 2]])


def test_find_simplex_on_grid_is_exact():
    g = grid(5)
    t = tetflip.Delaunay(g)
    rng = np.random.default_rng(5)
    q = rng.integers(0, 9, size=(2000, 3)) / 2.0  # on vertices, edges and faces
    s = t.find_simplex(q)
    assert (s >= 0).all()
    # each located point lies in the closed tetrahedron: barycentric coordinates >= 0
    T = t.transform[s]
    c = np.einsum("ijk,ik->ij", T[:, :3], q - T[:, 3])
    c = np.c_[c, 1 - c.sum(1)]
    assert c.min() > -1e-12
    assert (t.find_simplex(q + [4.5, 0, 0]) == -1).all()
