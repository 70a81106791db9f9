"""tetflip.triangulate: algorithms, criteria, stats, certificate, solid angles,
improve, writers and mesh-library conversions."""

import os
import threading
import time
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import tetflip

PTS = np.random.default_rng(21).random((300, 3))


@pytest.mark.parametrize("algorithm", ["fast", "trsph1", "trsph2", "trsph3"])
@pytest.mark.parametrize("criterion", ["sphere", "solid-angle"])
def test_algorithms_and_criteria(algorithm, criterion):
    t = tetflip.triangulate(PTS, algorithm=algorithm, criterion=criterion)
    assert isinstance(t, tetflip.Triangulation) and isinstance(t, tetflip.Delaunay)
    c = t.verify()
    assert c.valid, c.errors
    if criterion == "sphere":
        # Joe: TRSPH1 always gives the Delaunay triangulation; TRSPH2/3 a
        # pseudo-locally optimal one (Delaunay unless NLONT-configurations remain).
        assert c.pseudo_locally_optimal
        if algorithm in ("fast", "trsph1"):
            assert c.delaunay
        else:
            assert c.delaunay or c.nlont
    st = t.stats
    assert isinstance(st, tetflip.Stats)
    assert st.ntet == t.nsimplex and st.nbfc == len(t.convex_hull)
    assert st.n_input == st.n_vertices == 300 and st.n_duplicates == 0
    assert st.nfac == (4 * st.ntet + st.nbfc) // 2
    assert st.ltp == st.flips23 + st.flips32 + st.flips22 + st.flips44
    assert st.tim >= st.tinit >= 0
    if algorithm == "fast":
        assert st.algorithm == ("fast" if criterion == "sphere" else "fast+improve-solid-angle")
    else:
        assert st.algorithm.startswith("trsph" if criterion == "sphere" else "trmmsa")
    assert (t.find_simplex(PTS) >= 0).all()


def test_delaunay_results_are_the_same_tetrahedra():
    # In general position the Delaunay triangulation is unique: every algorithm whose
    # result the certificate calls Delaunay gives the same tetrahedra.
    ref = {frozenset(s) for s in tetflip.triangulate(PTS, algorithm="trsph1").simplices.tolist()}
    for a in ["fast", "trsph2", "trsph3"]:
        t = tetflip.triangulate(PTS, algorithm=a)
        if t.verify().delaunay:
            assert {frozenset(s) for s in t.simplices.tolist()} == ref


def test_solid_angles_and_improve():
    t = tetflip.triangulate(PTS)
    sa = t.solid_angles()
    assert sa.shape == (t.nsimplex, 4) and (sa > 0).all()
    # regular-ish check: the angles of the unit corner tetrahedron
    corner = tetflip.triangulate(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]]))
    assert corner.solid_angles()[0].max() == pytest.approx(np.pi / 2)
    msa = t.min_solid_angle()
    assert msa == pytest.approx(sa.min())
    u = t.improve("solid-angle")
    assert u is not t and u.criterion == "solid-angle"
    assert u.stats.algorithm == "improve-solid-angle"
    cert = u.verify()
    assert cert.valid
    assert u.min_solid_angle() >= msa
    assert (u.find_simplex(PTS) >= 0).all()
    # the original is untouched
    assert t.verify().delaunay
    back = u.improve("sphere")
    assert back.verify().delaunay


def test_certificate_of_bad_mesh():
    t = tetflip.triangulate(PTS)
    c = tetflip.certify(PTS, t.simplices[:-1])
    assert not c.valid and c.errors and not c
    swapped = t.simplices[:, [0, 1, 3, 2]]
    c = tetflip.certify(PTS, swapped)
    assert c.valid and c.delaunay and c.reoriented == t.nsimplex


def test_write_vtu(tmp_path):
    t = tetflip.triangulate(PTS[:50])
    out = t.write(tmp_path / "m.vtu", encoding="ascii")
    assert out == [str(tmp_path / "m.vtu")]
    root = ET.parse(out[0]).getroot()
    piece = root.find("UnstructuredGrid/Piece")
    assert int(piece.get("NumberOfPoints")) == 50
    assert int(piece.get("NumberOfCells")) == t.nsimplex
    arrays = {a.get("Name"): a.text.split() for a in piece.iter("DataArray")}
    np.testing.assert_array_equal(np.array(arrays["Points"], float).reshape(-1, 3), t.points)
    np.testing.assert_array_equal(np.array(arrays["connectivity"], int).reshape(-1, 4), t.simplices)
    assert arrays["types"] == ["10"] * t.nsimplex
    assert np.array(arrays["offsets"], int)[-1] == 4 * t.nsimplex
    with pytest.raises(ValueError):
        t.write(tmp_path / "m.vtu", neigh=True)
    with pytest.raises(ValueError):
        t.write(tmp_path / "m.obj")


def _rows(path):
    lines = [row.split() for row in open(path) if row.strip() and not row.startswith("#")]
    return lines[0], np.array(lines[1:], float)


def test_write_tetgen(tmp_path):
    pts = np.vstack([PTS[:40], PTS[:2]])
    t = tetflip.triangulate(pts)
    out = t.write(str(tmp_path / "m.ele"), neigh=True, face=True)
    assert [os.path.basename(p) for p in out] == ["m.node", "m.ele", "m.neigh", "m.face"]
    head, node = _rows(out[0])
    assert head == ["42", "3", "0", "0"]
    np.testing.assert_array_equal(node[:, 1:], pts)
    head, ele = _rows(out[1])
    assert head == [str(t.nsimplex), "4", "0"]
    np.testing.assert_array_equal(ele[:, 1:].astype(int), t.simplices)
    _, neigh = _rows(out[2])
    np.testing.assert_array_equal(neigh[:, 1:].astype(int), t.neighbors)
    _, face = _rows(out[3])
    np.testing.assert_array_equal(face[:, 1:].astype(int), t.convex_hull)


def test_to_meshio():
    meshio = pytest.importorskip("meshio")
    m = tetflip.triangulate(PTS[:50]).to_meshio()
    assert isinstance(m, meshio.Mesh) and m.cells[0].type == "tetra"


def test_to_pyvista():
    pytest.importorskip("pyvista")
    g = tetflip.triangulate(PTS[:50]).to_pyvista()
    assert g.n_cells > 0


def test_gil_released():
    big = np.random.default_rng(0).random((15000, 3))
    done = threading.Event()
    worker = threading.Thread(target=lambda: (tetflip.Delaunay(big), done.set()))
    t0 = time.perf_counter()
    worker.start()
    spins = 0
    while not done.is_set():
        spins += 1
        time.sleep(0.0005)
    worker.join()
    elapsed = time.perf_counter() - t0
    # With the GIL held for the whole construction the loop could hardly run.
    assert spins > min(50, elapsed / 0.0005 / 10), (spins, elapsed)


def _cospherical(r2=3 * 5 * 7):
    r = int(np.ceil(np.sqrt(r2)))
    g = np.arange(-r, r + 1)
    x, y, z = np.meshgrid(g, g, g, indexing="ij")
    keep = x * x + y * y + z * z == r2
    return np.stack([x[keep], y[keep], z[keep]], axis=1).astype(float)


def test_ties_and_seed_reach_the_engine():
    pts = _cospherical()
    pull = tetflip.Delaunay(pts, ties="pull")
    strict = tetflip.Delaunay(pts, ties="strict")
    auto = tetflip.Delaunay(pts)
    assert pull.nsimplex < strict.nsimplex
    np.testing.assert_array_equal(auto.simplices, pull.simplices)
    for t in (pull, strict):
        assert tetflip.certify(pts, t.simplices).delaunay
    t = tetflip.triangulate(pts, ties="strict", seed=5)
    assert t.stats.ntet == t.nsimplex and t.verify().delaunay
    # A seed changes the insertion order, not a unique Delaunay triangulation.
    a = tetflip.Delaunay(PTS[:300], seed=1)
    b = tetflip.Delaunay(PTS[:300], seed=2)
    assert sorted(map(tuple, np.sort(a.simplices, 1))) == sorted(map(tuple, np.sort(b.simplices, 1)))
    with pytest.raises(ValueError):
        tetflip.Delaunay(pts, ties="sideways")
    with pytest.raises(tetflip.TriangulationError, match="ties"):
        tetflip.triangulate(pts, algorithm="trsph1", ties="pull")
    inc = tetflip.Delaunay(pts[:40], incremental=True, ties="strict")
    inc.add_points(pts[40:])
    assert tetflip.certify(pts, inc.simplices).delaunay


def test_workers_give_the_same_simplices_for_any_count_above_one():
    # 40**3 grid points: degenerate, and large enough for the parallel passes.
    g = np.stack(np.meshgrid(*[np.arange(40.0)] * 3, indexing="ij"), -1).reshape(-1, 3)
    two = tetflip.Delaunay(g, workers=2)
    three = tetflip.Delaunay(g, workers=3)
    assert np.array_equal(two.simplices, three.simplices)
    assert np.array_equal(two.neighbors, three.neighbors)
    one = tetflip.triangulate(g, workers=1, ties="pull")
    many = tetflip.triangulate(g, workers=-1, ties="pull")
    canon = lambda s: np.unique(np.sort(s, axis=1), axis=0)  # noqa: E731
    assert np.array_equal(canon(one.simplices), canon(many.simplices))
    assert many.verify().delaunay


@pytest.mark.parametrize("workers", [0, -2, 1.5])
def test_bad_workers_are_refused(workers):
    with pytest.raises((ValueError, TypeError)):
        tetflip.Delaunay(np.random.default_rng(1).random((20, 3)), workers=workers)
