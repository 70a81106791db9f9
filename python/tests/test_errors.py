"""Bad input raises the documented exceptions, never crashes."""

import numpy as np
import pytest

import tetflip

GOOD = np.random.default_rng(41).random((20, 3))


@pytest.mark.parametrize(
    "points",
    [
        np.zeros((0, 3)),  # empty
        [],
        GOOD[:, :2],  # (n, 2)
        np.c_[GOOD, GOOD[:, :1]],  # (n, 4)
        GOOD.ravel(),  # 1-D
        GOOD[None],  # 3-D array
        GOOD.astype(complex),
        np.array([["a", "b", "c"]] * 5),
        [[0, 0, 0], [1, 0], [0, 1, 0], [0, 0, 1]],  # ragged
        5.0,
    ],
    ids=["empty", "empty-list", "n2", "n4", "1d", "3d", "complex", "strings", "ragged", "scalar"],
)
def test_bad_shapes_raise_value_error(points):
    with pytest.raises(ValueError):
        tetflip.Delaunay(points)
    with pytest.raises(ValueError):
        tetflip.triangulate(points)


def _with(value, where=(3, 1)):
    p = GOOD.copy()
    p[where] = value
    return p


@pytest.mark.parametrize(
    "points, match",
    [
        (_with(np.nan), "non-finite"),
        (_with(np.inf), "non-finite"),
        (_with(-np.inf), "non-finite"),
        (GOOD[:3], "at least 4"),
        (np.vstack([GOOD[:3], GOOD[:3]]), "at least 4"),
        (np.c_[GOOD[:, :2], np.zeros(20)], "co-planar"),
        (np.c_[np.round(GOOD[:, :2] * 8) / 8, np.round(GOOD[:, :2] * 8) / 8 @ [1.0, 2.0]], "co-planar"),
        (np.outer(np.arange(10.0), [1.0, 2.0, 3.0]), "collinear"),
    ],
    ids=["nan", "inf", "-inf", "three", "dups-of-three", "plane-z0", "plane", "line"],
)
def test_degenerate_raise_triangulation_error(points, match):
    for make in (tetflip.Delaunay, tetflip.triangulate):
        with pytest.raises(tetflip.TriangulationError, match=match):
            make(points)
    assert issubclass(tetflip.TriangulationError, ValueError)
    with pytest.raises(ValueError):
        tetflip.interpolate.LinearNDInterpolator(points, np.zeros(len(points)))


def test_bad_options():
    with pytest.raises(ValueError, match="algorithm"):
        tetflip.triangulate(GOOD, algorithm="qhull")
    with pytest.raises(ValueError, match="criterion"):
        tetflip.triangulate(GOOD, criterion="volume")
    t = tetflip.triangulate(GOOD)
    with pytest.raises(ValueError):
        t.improve("volume")


def test_bad_queries():
    t = tetflip.Delaunay(GOOD)
    for xi in [np.zeros((5, 2)), np.zeros(4), 1.0, [["x", "y", "z"]]]:
        with pytest.raises(ValueError):
            t.find_simplex(xi)
    with pytest.raises(ValueError):
        t.lift_points(np.zeros((3, 2)))
    with pytest.raises(ValueError):
        t.plane_distance(np.zeros(2))


def test_add_points_bad_input_keeps_state():
    t = tetflip.Delaunay(GOOD, incremental=True)
    n = t.nsimplex
    with pytest.raises(ValueError):
        t.add_points(np.zeros((3, 2)))
    with pytest.raises(ValueError):
        t.add_points([[np.nan, 0, 0]])
    assert t.nsimplex == n and t.npoints == 20


def test_certify_bad_input():
    with pytest.raises(ValueError):
        tetflip.certify(GOOD, np.zeros((3, 3), int))
    with pytest.raises(ValueError):
        tetflip.certify(GOOD, [[0, 1, 2, 99]])


# The panic audit (docs/panic-audit.md): a Rust panic inside the extension is a
# RuntimeError (an Exception), never an abort and never pyo3's PanicException
# (a BaseException, which `except Exception` would not catch).
@pytest.mark.parametrize("on_worker", [False, True], ids=["caller", "worker"])
def test_a_panic_is_a_runtime_error(on_worker):
    from tetflip import _tetflip

    with pytest.raises(RuntimeError, match="internal error in tetflip: tetflip test hook") as e:
        _tetflip._raise_panic(on_worker)
    assert isinstance(e.value, Exception)
    # The extension still works afterwards.
    assert tetflip.triangulate(GOOD).nsimplex > 0


def test_vertex_adjacency_of_too_many_points_is_a_value_error():
    # It allocated n + 1 counters for any n: 2**63 was a capacity-overflow
    # panic (PanicException), a little less an abort on the failed allocation.
    from tetflip import _tetflip

    s = np.array([[0, 1, 2, 3]], dtype=np.int32)
    for n in [2**63, 2**40, 2**31]:
        with pytest.raises(ValueError, match="more than the"):
            _tetflip.vertex_neighbor_vertices(n, s)
    ip, ix = _tetflip.vertex_neighbor_vertices(4, s)
    assert ip.tolist() == [0, 3, 6, 9, 12] and len(ix) == 12


def test_locator_and_transform_on_odd_arguments():
    from tetflip import _tetflip

    t = tetflip.Delaunay(GOOD)
    s = t.simplices.astype(np.int32)
    with pytest.raises(ValueError):
        _tetflip.Locator(GOOD, s, np.zeros((1, 4), np.int32))
    with pytest.raises(ValueError):
        _tetflip.Locator(GOOD, s, np.full(s.shape, 10**6, np.int32))
    for tol in [np.nan, np.inf, -1.0]:
        t.find_simplex([[np.nan, 0, 0], [np.inf, 1, 1], [0.5, 0.5, 0.5]], tol=tol)
    bad = np.zeros((1, 4), np.int32)
    assert np.isnan(_tetflip.transform(GOOD, bad)).all()
    assert (_tetflip.orientations(GOOD, bad) == 0).all()


def test_more_points_than_a_triangulation_can_have_is_refused_before_any_work():
    # A zero-stride view: 2**31 rows that take 24 bytes of memory. Any copy of
    # it (51 GB) or any work on it would be the bug; the count alone decides.
    from tetflip import _tetflip

    n = _tetflip.MAX_POINTS + 1
    huge = np.lib.stride_tricks.as_strided(np.zeros(3), shape=(n, 3), strides=(0, 8))
    match = f"{n} points is more than the {_tetflip.MAX_POINTS} a triangulation can have"
    for make in (tetflip.Delaunay, tetflip.triangulate):
        with pytest.raises(tetflip.TriangulationError, match=match):
            make(huge)
    # The native layer checks too, before it would copy the non-contiguous rows.
    s = np.zeros((1, 4), np.int32)
    for call in (
        lambda: _tetflip.triangulate(huge, "fast", "sphere"),
        lambda: _tetflip.Incremental(huge),
        lambda: _tetflip.certify(huge, s),
        lambda: _tetflip.improve(huge, s, "sphere"),
    ):
        with pytest.raises(tetflip.TriangulationError, match=match):
            call()


def test_array_shapes_not_backed_by_memory_are_a_memory_error():
    # A zero-stride view has any shape for a few bytes. The bindings allocated
    # its row count with Vec::with_capacity (or collected a copy), and a failed
    # allocation aborts the process; now it is a MemoryError. (2**58 rows of 16
    # bytes is more than any address space.)
    from tetflip import _tetflip

    t = tetflip.Delaunay(GOOD)
    s = t.simplices.astype(np.int32)
    rows = np.lib.stride_tricks.as_strided(np.zeros(4, np.int32), shape=(2**58, 4), strides=(0, 4))
    queries = np.lib.stride_tricks.as_strided(np.zeros(3), shape=(2**57, 3), strides=(0, 8))
    for call in (
        lambda: _tetflip.certify(GOOD, rows),
        lambda: _tetflip.transform(GOOD, rows),
        lambda: _tetflip.orientations(GOOD, rows),
        lambda: _tetflip.vertex_neighbor_vertices(len(GOOD), rows),
        lambda: _tetflip.Locator(GOOD, s, t.neighbors.astype(np.int32)).find(queries, 0.0),
    ):
        with pytest.raises(MemoryError, match="cannot allocate"):
            call()
