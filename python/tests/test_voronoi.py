"""tetflip.Voronoi: scipy's attributes, exact combinatorics on degenerate input."""

import numpy as np
import pytest
import scipy.spatial as ss

import tetflip


def _grid(n):
    g = np.arange(float(n))
    return np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)


def _match_vertices(ours, theirs):
    """Index of scipy's vertex for each of ours (a bijection, within 1e-12 relative)."""
    d, j = ss.cKDTree(theirs).query(ours)
    scale = np.maximum(1.0, np.abs(ours).max(axis=1))
    assert (d <= 1e-12 * scale).all(), d.max()
    assert len(set(j.tolist())) == len(ours) == len(theirs)
    return j


def _in_wedge_point(pts, vor, r):
    """A point far out on the one-vertex unbounded ridge r, and whether its two
    nearest points are the ridge's (tied) with the third clearly farther."""
    p, q = vor.ridge_points[r]
    v = vor.vertices[vor.ridge_vertices[r][0]]
    # The ridge's hull faces' outward normals, projected into the bisector plane,
    # bound the wedge; their sum points into it.
    hull = ss.ConvexHull(pts)
    dirs = []
    for simplex, eq in zip(hull.simplices, hull.equations):
        if p in simplex and q in simplex:
            dirs.append(eq[:3])
    assert len(dirs) == 2
    w = dirs[0] + dirs[1]
    x = v + np.linalg.norm(v - pts[p]) * w / np.linalg.norm(w)
    d = np.linalg.norm(pts - x, axis=1)
    order = np.argsort(d)
    return set(order[:2].tolist()) == {p, q} and abs(d[p] - d[q]) <= 1e-9 * d[p] and d[order[2]] > d[p]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_scipy_equality_in_general_position(seed):
    pts = np.random.default_rng(seed).random((500, 3))
    ours, theirs = tetflip.Voronoi(pts), ss.Voronoi(pts)
    j = _match_vertices(ours.vertices, theirs.vertices)
    a = {tuple(x) for x in ours.ridge_points.tolist()}
    b = {tuple(sorted(x)) for x in theirs.ridge_points.tolist()}
    # Qhull leaves out the unbounded ridges with one finite vertex (a wedge
    # between two rays); they are faces, and tetflip lists them. Everything else agrees.
    assert b <= a
    extra = [r for r, pq in enumerate(ours.ridge_points.tolist()) if tuple(pq) not in b]
    for r in extra:
        assert len(ours.ridge_vertices[r]) == 2 and ours.ridge_vertices[r][-1] == -1
        assert _in_wedge_point(pts, ours, r)
    # The same vertices on every common ridge, and in every region.
    theirs_ridges = {tuple(sorted(pq)): set(rv) for pq, rv in zip(theirs.ridge_points.tolist(), theirs.ridge_vertices)}
    for pq, rv in zip(ours.ridge_points.tolist(), ours.ridge_vertices):
        if tuple(pq) in theirs_ridges:
            mapped = {-1 if x == -1 else int(j[x]) for x in rv}
            assert mapped == theirs_ridges[tuple(pq)]
    for i in range(len(pts)):
        mine = {-1 if x == -1 else int(j[x]) for x in ours.regions[ours.point_region[i]]}
        assert mine == set(theirs.regions[theirs.point_region[i]])


def test_grid_cells_are_unit_cubes():
    n = 5
    pts = _grid(n)
    vor = tetflip.Voronoi(pts)
    # One vertex per grid cube, at its centre.
    centres = _grid(n - 1) + 0.5
    assert len(vor.vertices) == (n - 1) ** 3
    _match_vertices(vor.vertices, centres)
    # Ridges only between axis neighbours.
    d = np.linalg.norm(pts[vor.ridge_points[:, 0]] - pts[vor.ridge_points[:, 1]], axis=1)
    assert (d == 1.0).all() and len(d) == 3 * n * n * (n - 1)
    interior = ((pts > 0) & (pts < n - 1)).all(axis=1)
    assert np.abs(vor.volumes[interior] - 1.0).max() < 1e-12
    assert np.isinf(vor.volumes[~interior]).all()
    for i in np.nonzero(interior)[0]:
        assert len(vor.regions[vor.point_region[i]]) == 8
    finite = np.isfinite(vor.ridge_areas)
    assert np.abs(vor.ridge_areas[finite] - 1.0).max() < 1e-12


def test_bounded_volumes_equal_convex_hulls():
    pts = np.random.default_rng(4).random((400, 3))
    vor = tetflip.Voronoi(pts)
    bounded = np.isfinite(vor.volumes)
    assert bounded.sum() > 300
    for i in np.nonzero(bounded)[0]:
        hull = ss.ConvexHull(vor.vertices[vor.regions[vor.point_region[i]]])
        assert abs(hull.volume - vor.volumes[i]) <= 1e-9 * hull.volume


def test_csr_lists_and_ridge_dict_agree():
    pts = np.random.default_rng(5).random((200, 3))
    vor = tetflip.Voronoi(pts)
    indptr, idx = vor.ridge_vertices_csr
    assert [idx[a:b].tolist() for a, b in zip(indptr[:-1], indptr[1:])] == vor.ridge_vertices
    indptr, idx = vor.regions_csr
    assert [idx[a:b].tolist() for a, b in zip(indptr[:-1], indptr[1:])] == vor.regions
    assert len(vor.ridge_dict) == len(vor.ridge_points)
    assert vor.point_region.shape == (200,) and vor.npoints == 200 and vor.ndim == 3
    assert (vor.min_bound == pts.min(axis=0)).all() and (vor.max_bound == pts.max(axis=0)).all()
    assert "200 points" in repr(vor)


def test_duplicates_share_the_region_of_their_twin():
    pts = _grid(3)
    pts = np.vstack([pts, pts[13], pts[0]])
    vor = tetflip.Voronoi(pts)
    assert vor.point_region[27] == vor.point_region[13]
    assert vor.point_region[28] == vor.point_region[0]
    assert len(vor.regions) == 27
    assert not np.isin(vor.ridge_points, [27, 28]).any()
    assert vor.volumes[27] == vor.volumes[13] and abs(vor.volumes[13] - 1.0) < 1e-12


def test_the_same_diagram_for_every_tie_rule():
    pts = np.random.default_rng(6).integers(0, 4, size=(120, 3)).astype(float)

    def shape(vor):
        out = {}
        for pq, rv in zip(vor.ridge_points.tolist(), vor.ridge_vertices):
            out[tuple(pq)] = frozenset(tuple(np.round(vor.vertices[x], 9)) if x >= 0 else None for x in rv)
        return out

    base = shape(tetflip.Voronoi(pts))
    for ties in ["strict", "pull"]:
        for workers in [1, 2]:
            assert shape(tetflip.Voronoi(pts, ties=ties, workers=workers)) == base


def test_incremental_recomputes():
    rng = np.random.default_rng(7)
    a, b = rng.random((100, 3)), rng.random((50, 3))
    vor = tetflip.Voronoi(a, incremental=True)
    vor.add_points(b)
    full = tetflip.Voronoi(np.vstack([a, b]))
    assert {tuple(x) for x in vor.ridge_points.tolist()} == {tuple(x) for x in full.ridge_points.tolist()}
    vor.close()
    with pytest.raises(RuntimeError):
        vor.add_points(b)
    with pytest.raises(RuntimeError):
        tetflip.Voronoi(a).add_points(b)


def test_bad_input():
    with pytest.raises(tetflip.TriangulationError, match="co-planar|coplanar"):
        tetflip.Voronoi(np.c_[np.random.default_rng(0).random((10, 2)), np.zeros(10)])
    with pytest.raises(ValueError, match="shape"):
        tetflip.Voronoi(np.zeros((5, 2)))
    with pytest.raises(tetflip.TriangulationError, match="finite"):
        tetflip.Voronoi(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, np.nan]]))
    with pytest.raises(NotImplementedError):
        tetflip.Voronoi(np.eye(3), furthest_site=True)
    with pytest.raises(ValueError, match="ties"):
        tetflip.Voronoi(np.eye(3), ties="x")


# -- cells in a box -------------------------------------------------------------


def test_cells_fill_the_box():
    pts = np.random.default_rng(8).random((100_000, 3)) * [1.0, 2.0, 0.5]
    cells = tetflip.voronoi_cells(pts, box=([0, 0, 0], [1, 2, 0.5]))
    assert abs(cells.volumes.sum() - 1.0) < 1e-12
    assert (cells.volumes > 0).all()
    assert len(cells) == len(pts) and cells.cell_faces[-1] == len(cells.face_neighbors)


def test_cells_equal_voro_plus_plus():
    pyvoro = pytest.importorskip("pyvoro")
    pts = np.random.default_rng(9).random((2000, 3))
    ours = tetflip.voronoi_cells(pts, [0, 0, 0, 1, 1, 1])
    theirs = pyvoro.compute_voronoi(pts.tolist(), [[0, 1], [0, 1], [0, 1]], 0.1)
    vol = np.array([c["volume"] for c in theirs])
    assert np.abs(ours.volumes - vol).max() <= 1e-9 * vol.min()
    for i, c in enumerate(theirs):
        # The same neighbours, walls included (voro++'s -1..-6), with the same areas.
        mine = sorted(zip(ours.neighbors(i).tolist(), ours.areas(i).tolist()))
        verts = np.array(c["vertices"])
        areas = []
        for f in c["faces"]:
            v = verts[f["vertices"]]
            areas.append(np.linalg.norm(np.cross(v[1:-1] - v[0], v[2:] - v[0]).sum(axis=0)) / 2)
        theirs_faces = sorted(zip([f["adjacent_cell"] for f in c["faces"]], areas))
        assert [n for n, _ in mine] == [n for n, _ in theirs_faces]
        assert np.allclose([a for _, a in mine], [a for _, a in theirs_faces], rtol=1e-9, atol=1e-14)


def test_grid_cells_are_unit_cubes_in_a_box():
    pts = _grid(5)
    cells = tetflip.voronoi_cells(pts, [-0.5] * 3 + [4.5] * 3)
    assert np.abs(cells.volumes - 1.0).max() < 1e-12
    assert (np.diff(cells.cell_faces) == 6).all() and (np.diff(cells.cell_vertices) == 8).all()
    # Points on the walls: the box is the grid's own bounds.
    cells = tetflip.voronoi_cells(pts, [0] * 3 + [4] * 3)
    assert abs(cells.volumes.sum() - 64.0) < 1e-12 and abs(cells.volumes[0] - 0.125) < 1e-15


def test_cell_faces_are_outward_and_shared():
    pts = np.random.default_rng(10).random((300, 3))
    cells = tetflip.voronoi_cells(pts, [0, 0, 0, 1, 1, 1])
    seen = {}
    for i in range(len(pts)):
        v = cells.cell_points(i)
        for face, j, area in zip(cells.faces(i), cells.neighbors(i), cells.areas(i)):
            f = v[face]
            normal = np.cross(f[1:-1] - f[0], f[2:] - f[0]).sum(axis=0)
            assert normal @ (f.mean(axis=0) - pts[i]) > 0
            assert abs(np.linalg.norm(normal) / 2 - area) <= 1e-12
            if j >= 0:
                seen[(i, int(j))] = area
    for (i, j), a in seen.items():
        assert abs(seen[(j, i)] - a) <= 1e-12


def test_cells_of_duplicates_and_bad_boxes():
    pts = np.vstack([_grid(3), [[1.0, 1.0, 1.0]]])
    cells = tetflip.voronoi_cells(pts, [-0.5] * 3 + [2.5] * 3)
    assert cells.volumes[27] == 0.0 and abs(cells.volumes[13] - 1.0) < 1e-12
    assert len(cells.neighbors(27)) == 0 and 27 not in cells.face_neighbors
    with pytest.raises(tetflip.TriangulationError, match=r"point 2 \(0 0 2\) is outside the box"):
        tetflip.voronoi_cells(pts, [0, 0, 0, 2, 2, 1.5])
    with pytest.raises(tetflip.TriangulationError, match="box"):
        tetflip.voronoi_cells(pts, [0, 0, 0, 2, 0, 2])
    with pytest.raises(ValueError, match="six numbers"):
        tetflip.voronoi_cells(pts, [0, 0, 2, 2])
    with pytest.raises(ValueError, match="letters"):
        tetflip.voronoi_cells(pts, [0, 0, 0, 2, 2, 2], periodic="xw")
    with pytest.raises(tetflip.TriangulationError, match="outside the box"):
        tetflip.voronoi_cells(pts, [0, 0, 0, 2, 2, 2], periodic=True)  # x = 2 is not in [0, 2)


def test_cells_to_pyvista():
    pv = pytest.importorskip("pyvista")
    cells = tetflip.voronoi_cells(_grid(3), [-0.5] * 3 + [2.5] * 3)
    grid = cells.to_pyvista()
    assert isinstance(grid, pv.UnstructuredGrid) and grid.n_cells == 27
    assert abs(grid.compute_cell_sizes()["Volume"].sum() - 27.0) < 1e-9


def test_periodic_cells_fill_the_box_and_equal_voro_plus_plus():
    pts = np.random.default_rng(11).random((100_000, 3)) * [1.0, 2.0, 0.5]
    cells = tetflip.voronoi_cells(pts, ([0, 0, 0], [1, 2, 0.5]), periodic=True)
    assert abs(cells.volumes.sum() - 1.0) < 1e-12
    pyvoro = pytest.importorskip("pyvoro")
    small = pts[:2000]
    ours = tetflip.voronoi_cells(small, ([0, 0, 0], [1, 2, 0.5]), periodic="xyz")
    theirs = pyvoro.compute_voronoi(small.tolist(), [[0, 1], [0, 2], [0, 0.5]], 0.2, periodic=[True] * 3)
    vol = np.array([c["volume"] for c in theirs])
    assert np.abs(ours.volumes - vol).max() <= 1e-9 * vol.min()
    for i, c in enumerate(theirs):
        assert sorted(ours.neighbors(i).tolist()) == sorted(f["adjacent_cell"] for f in c["faces"])


def test_periodic_shifts_name_the_image_across_each_face():
    pts = np.random.default_rng(12).random((500, 3))
    cells = tetflip.voronoi_cells(pts, [0, 0, 0, 1, 1, 1], periodic=True)
    # Each face lies on the bisector of the point and the named image of its neighbour.
    for i in range(len(pts)):
        v = cells.cell_points(i)
        for face, j, k in zip(cells.faces(i), cells.neighbors(i), cells.shifts(i)):
            s = pts[j] + k
            c = v[face].mean(axis=0)
            assert abs(np.linalg.norm(c - pts[i]) - np.linalg.norm(c - s)) < 1e-9
    assert (cells.face_shifts != 0).any()
    assert not tetflip.voronoi_cells(pts, [0, 0, 0, 1, 1, 1]).face_shifts.any()


def _freud_box_and_points(n, seed):
    """A freud triclinic box, n points in it (float32 values, as freud takes them) and
    our box and tilts for it."""
    freud = pytest.importorskip("freud")
    lx, ly, lz = 2.0, 1.5, 1.0
    box = freud.box.Box(lx, ly, lz, 0.3, -0.2, 0.25)
    rng = np.random.default_rng(seed)
    pts = np.asarray(box.make_absolute(rng.random((n, 3))), dtype=np.float32).astype(np.float64)
    m = box.to_matrix()  # columns: the lattice vectors
    lo = -(m[:, 0] + m[:, 1] + m[:, 2]) / 2
    return freud, box, pts, (lo, lo + [lx, ly, lz]), [m[0, 1], m[0, 2], m[1, 2]]


def test_triclinic_cells_equal_freud():
    freud, box, pts, ours_box, tilt = _freud_box_and_points(3000, 5)
    ours = tetflip.voronoi_cells(pts, ours_box, periodic=True, tilt=tilt)
    assert abs(ours.volumes.sum() - 3.0) < 1e-12
    theirs = freud.locality.Voronoi().compute((box, pts.astype(np.float32)))
    assert np.abs(ours.volumes - theirs.volumes).max() <= 1e-9 * theirs.volumes.min()
    # Every face freud reports is ours, with its area. Not the converse: freud's
    # neighbour list leaves out about 2.6 % of the faces (as many in an orthorhombic
    # box, where ours equal voro++'s; one checked by brute force: its vertices are
    # equidistant from the point, the neighbour and two more, nearer than any
    # other image). The faces are checked against the cells among the images in
    # the core's tests (triclinic_cells_are_the_cells_among_the_images).
    faces = [dict() for _ in pts]
    for i, j, w in zip(theirs.nlist.query_point_indices, theirs.nlist.point_indices, theirs.nlist.weights):
        faces[i][int(j)] = faces[i].get(int(j), 0.0) + float(w)
    for i in range(len(pts)):
        mine = {}
        for j, a in zip(ours.neighbors(i).tolist(), ours.areas(i).tolist()):
            mine[j] = mine.get(j, 0.0) + a
        for j, a in faces[i].items():
            assert abs(mine.pop(j) - a) <= 1e-5 * a, (i, j)


def test_triclinic_shifts_name_the_image_and_bad_input():
    _, _, pts, box, tilt = _freud_box_and_points(400, 6)
    cells = tetflip.voronoi_cells(pts, box, periodic=True, tilt=tilt)
    assert np.allclose(cells.lattice, [[2.0, 0, 0], [0.45, 1.5, 0], [-0.2, 0.25, 1.0]])
    # Each face lies on the bisector of the point and the named image of its neighbour.
    for i in range(len(pts)):
        v = cells.cell_points(i)
        for face, j, k in zip(cells.faces(i), cells.neighbors(i), cells.shifts(i)):
            s = pts[j] + k @ cells.lattice
            c = v[face].mean(axis=0)
            assert abs(np.linalg.norm(c - pts[i]) - np.linalg.norm(c - s)) < 1e-9
    with pytest.raises(ValueError, match="periodic=True"):
        tetflip.voronoi_cells(pts, box, periodic="xy", tilt=tilt)
    with pytest.raises(ValueError, match="three finite"):
        tetflip.voronoi_cells(pts, box, periodic=True, tilt=[0.1, np.nan, 0])
    with pytest.raises(tetflip.TriangulationError, match="exceed the box"):
        tetflip.voronoi_cells(pts, box, periodic=True, tilt=[5.0, 0, 0])
    # A point beyond the tilted high x face (inside the axis-aligned box).
    outside = np.vstack([pts, [[box[1][0] - 0.01, box[0][1] + 0.01, box[0][2] + 0.5]]])
    with pytest.raises(tetflip.TriangulationError, match="point 400"):
        tetflip.voronoi_cells(outside, box, periodic=True, tilt=tilt)


def test_periodic_grid_and_mixed_walls():
    pts = _grid(4)
    cells = tetflip.voronoi_cells(pts, [0, 0, 0, 4, 4, 4], periodic=True)
    assert np.abs(cells.volumes - 1.0).max() < 1e-12 and (np.diff(cells.cell_faces) == 6).all()
    # Periodic in x and z only; walls at y = -0.5 and 3.5.
    cells = tetflip.voronoi_cells(pts, [0, -0.5, 0, 4, 3.5, 4], periodic="xz")
    assert np.abs(cells.volumes - 1.0).max() < 1e-12
    walls = set(cells.face_neighbors[cells.face_neighbors < 0].tolist())
    assert walls == {-3, -4}


def test_the_same_diagram_and_cells_for_any_thread_count():
    # Enough points for the engine's parallel passes, whose triangulation lists its
    # tetrahedra in another order than one thread's: the diagram must not follow it.
    rng = np.random.default_rng(21)
    for pts in (rng.random((120_000, 3)), _grid(14).astype(float)):
        lo, hi = pts.min(axis=0) - 0.25, pts.max(axis=0) + 0.25
        box = np.concatenate([lo, hi])
        runs = []
        for workers in (1, 2):
            v = tetflip.Voronoi(pts, workers=workers)
            c = tetflip.voronoi_cells(pts, box, workers=workers)
            p = tetflip.voronoi_cells(pts, box, periodic=True, workers=workers)
            m = tetflip.voronoi_cells(pts, box, workers=workers, polyhedra=False)
            runs.append((v, c, p, m))
        v1, c1, p1, m1 = runs[0]
        for v, c, p, m in runs[1:]:
            for f in ("volumes", "cell_faces", "face_neighbors", "face_shifts", "face_areas"):
                assert np.array_equal(getattr(m, f), getattr(m1, f)), f
            for f in ("vertices", "ridge_points", "point_region", "volumes"):
                assert np.array_equal(getattr(v, f), getattr(v1, f)), f
            for f in ("ridge_vertices_csr", "regions_csr"):
                assert all(np.array_equal(x, y) for x, y in zip(getattr(v, f), getattr(v1, f))), f
            for a, b in ((c, c1), (p, p1)):
                for f in (
                    "volumes",
                    "cell_faces",
                    "face_neighbors",
                    "face_shifts",
                    "face_areas",
                    "face_offsets",
                    "face_vertices",
                    "vertices",
                ):
                    assert np.array_equal(getattr(a, f), getattr(b, f)), f


def _sorted_faces(cells, i):
    return sorted(zip(cells.neighbors(i).tolist(), cells.shifts(i).tolist(), cells.areas(i).tolist()))


@pytest.mark.parametrize("periodic", [False, "xz", True, "tilted"])
def test_measures_without_polyhedra_equal_the_cells(periodic):
    rng = np.random.default_rng(31)
    pts = np.concatenate([rng.random((3000, 3)), _grid(4) / 4.0])
    box = [0, 0, 0, 1, 1, 1]
    kw = {}
    if periodic == "tilted":
        # Moved into the tilted box by their fractional coordinates.
        tilt = (0.25, -0.125, 0.375)
        lattice = np.array([[1, 0, 0], [tilt[0], 1, 0], [tilt[1], tilt[2], 1]])
        pts, periodic, kw = pts @ lattice, True, {"tilt": tilt}
    full = tetflip.voronoi_cells(pts, box, periodic, **kw)
    m = tetflip.voronoi_cells(pts, box, periodic, polyhedra=False, **kw)
    assert not m.polyhedra and full.polyhedra
    assert m.vertices is None and m.face_offsets is None and m.face_vertices is None and m.cell_vertices is None
    assert np.array_equal(m.cell_faces, full.cell_faces)
    assert np.abs(m.volumes - full.volumes).max() <= 1e-12
    assert abs(m.volumes.sum() - 1.0) <= 1e-12
    for i in range(len(pts)):
        # Each cell's faces by increasing neighbour, the cells' own faces.
        assert (np.diff(m.neighbors(i)) >= 0).all()
        ours, theirs = _sorted_faces(m, i), _sorted_faces(full, i)
        assert [f[:2] for f in ours] == [f[:2] for f in theirs], i
        assert np.allclose([f[2] for f in ours], [f[2] for f in theirs], rtol=0, atol=1e-12)


def test_measures_without_polyhedra_equal_voro_plus_plus_and_refuse_polyhedra_calls():
    pyvoro = pytest.importorskip("pyvoro")
    pts = np.random.default_rng(10).random((2000, 3))
    m = tetflip.voronoi_cells(pts, [0, 0, 0, 1, 1, 1], polyhedra=False)
    theirs = pyvoro.compute_voronoi(pts.tolist(), [[0, 1], [0, 1], [0, 1]], 0.1)
    vol = np.array([c["volume"] for c in theirs])
    assert np.abs(m.volumes - vol).max() <= 1e-9 * vol.min()
    for i, c in enumerate(theirs):
        assert sorted(m.neighbors(i).tolist()) == sorted(f["adjacent_cell"] for f in c["faces"])
    for call in (lambda: m.to_pyvista(), lambda: m.faces(0), lambda: m.cell_points(0)):
        with pytest.raises(ValueError, match="polyhedra=True"):
            call()
    with pytest.raises(tetflip.TriangulationError, match="outside"):
        tetflip.voronoi_cells(pts, [0, 0, 0, 1, 1, 0.5], polyhedra=False)
