"""tetflip.Delaunay against scipy.spatial.Delaunay on points in general position."""

import numpy as np
import pytest

scipy_spatial = pytest.importorskip("scipy.spatial")

from conftest import vertex_set_index  # noqa: E402

import tetflip  # noqa: E402


def both(points):
    return tetflip.Delaunay(points), scipy_spatial.Delaunay(points)


def test_simplices_equal_as_vertex_sets(general_points):
    t, s = both(general_points)
    assert t.nsimplex == s.nsimplex
    assert set(vertex_set_index(t.simplices)) == set(vertex_set_index(s.simplices))


def test_every_simplex_positively_oriented(general_points):
    t = tetflip.Delaunay(general_points)
    p = t.points[t.simplices]
    det = np.linalg.det(p[:, 1:] - p[:, :1])
    assert (det > 0).all()
    assert (tetflip._tetflip.orientations(t.points, t.simplices) == 1).all()


def test_dtypes_and_counts(general_points):
    t, s = both(general_points)
    for name in ["simplices", "neighbors", "convex_hull", "vertex_to_simplex", "coplanar"]:
        assert getattr(t, name).dtype == getattr(s, name).dtype == np.intc, name
    assert t.vertex_neighbor_vertices[0].dtype == np.intc
    assert t.vertex_neighbor_vertices[1].dtype == np.intc
    assert t.find_simplex(general_points[:3]).dtype == s.find_simplex(general_points[:3]).dtype
    assert (t.ndim, t.npoints, t.nsimplex) == (s.ndim, s.npoints, s.nsimplex)
    assert t.transform.shape == s.transform.shape
    assert t.equations.shape == s.equations.shape
    assert t.coplanar.shape == s.coplanar.shape == (0, 3)
    np.testing.assert_array_equal(t.min_bound, s.min_bound)
    np.testing.assert_array_equal(t.max_bound, s.max_bound)
    np.testing.assert_array_equal(t.points, s.points)


def test_points_not_copied():
    p = np.random.default_rng(5).random((40, 3))
    assert tetflip.Delaunay(p).points is p


def test_neighbors_agree(general_points):
    t, s = both(general_points)
    smap = vertex_set_index(s.simplices)
    t_to_s = np.array([smap[frozenset(map(int, x))] for x in t.simplices])
    for i, simp in enumerate(t.simplices):
        j = t_to_s[i]
        for k, v in enumerate(simp):
            kk = int(np.nonzero(s.simplices[j] == v)[0][0])
            mine = t.neighbors[i, k]
            theirs = s.neighbors[j, kk]
            assert (mine == -1) == (theirs == -1)
            if mine != -1:
                assert t_to_s[mine] == theirs
                # the neighbour shares the face opposite v
                assert v not in t.simplices[mine]
                assert len(set(simp) & set(t.simplices[mine])) == 3


def test_convex_hull_agrees_and_is_outward(general_points):
    t, s = both(general_points)
    mine = {tuple(sorted(f)) for f in t.convex_hull.tolist()}
    theirs = {tuple(sorted(f)) for f in s.convex_hull.tolist()}
    assert mine == theirs and len(mine) == len(t.convex_hull)
    c = t.points.mean(axis=0)
    a, b, d = (t.points[t.convex_hull[:, i]] for i in range(3))
    normal = np.cross(b - a, d - a)
    assert (np.einsum("ij,ij->i", normal, a - c) > 0).all()


def test_vertex_neighbor_vertices_agree(general_points):
    t, s = both(general_points)
    ip, ix = t.vertex_neighbor_vertices
    sip, six = s.vertex_neighbor_vertices
    assert len(ip) == len(sip) == t.npoints + 1
    for v in range(t.npoints):
        mine = ix[ip[v] : ip[v + 1]]
        assert list(mine) == sorted(set(mine.tolist()))
        assert set(mine.tolist()) == set(six[sip[v] : sip[v + 1]].tolist())


def test_vertex_to_simplex(general_points):
    t = tetflip.Delaunay(general_points)
    v2s = t.vertex_to_simplex
    for v in range(t.npoints):
        assert v in t.simplices[v2s[v]]


def test_find_simplex_agrees(general_points):
    t, s = both(general_points)
    rng = np.random.default_rng(42)
    lo, hi = general_points.min(0), general_points.max(0)
    q = lo + (hi - lo) * (rng.random((4000, 3)) * 1.2 - 0.1)
    mine = t.find_simplex(q)
    theirs = s.find_simplex(q)
    assert ((mine == -1) == (theirs == -1)).all()
    inside = mine >= 0
    assert inside.sum() > 1000 and (~inside).sum() > 100
    for a, b in zip(t.simplices[mine[inside]], s.simplices[theirs[inside]]):
        assert set(a) == set(b)
    # vectorized over any leading shape
    assert t.find_simplex(q.reshape(40, 100, 3)).shape == (40, 100)
    np.testing.assert_array_equal(t.find_simplex(q.reshape(40, 100, 3)).ravel(), mine)
    # bruteforce gives the same tetrahedra
    np.testing.assert_array_equal(t.find_simplex(q[:300], bruteforce=True), mine[:300])
    # each vertex lies in a simplex containing it
    f = t.find_simplex(general_points)
    assert (f >= 0).all()


def test_find_simplex_scalar_and_nan():
    p = np.random.default_rng(3).random((50, 3))
    t = tetflip.Delaunay(p)
    assert t.find_simplex(p.mean(0)).shape == ()
    assert t.find_simplex([np.nan, 0.5, 0.5]) == -1
    assert t.find_simplex([10.0, 0.5, 0.5]) == -1
    assert t.find_simplex(np.zeros((0, 3))).shape == (0,)


def test_transform_agrees(general_points):
    t, s = both(general_points)
    smap = vertex_set_index(s.simplices)
    rng = np.random.default_rng(7)
    x = general_points.mean(0) + rng.normal(size=3) * 0.1
    for i in range(0, t.nsimplex, max(1, t.nsimplex // 200)):
        j = smap[frozenset(map(int, t.simplices[i]))]
        T, S = t.transform[i], s.transform[j]
        c = T[:3] @ (x - T[3])
        c = np.append(c, 1 - c.sum())
        d = S[:3] @ (x - S[3])
        d = np.append(d, 1 - d.sum())
        mine = dict(zip(t.simplices[i].tolist(), c))
        theirs = dict(zip(s.simplices[j].tolist(), d))
        for v in mine:
            assert mine[v] == pytest.approx(theirs[v], rel=1e-9, abs=1e-9)
        # barycentric coordinates reproduce x
        np.testing.assert_allclose(c @ t.points[t.simplices[i]], x, rtol=1e-9, atol=1e-9)


def test_lift_equations_plane_distance(general_points):
    t, s = both(general_points)
    z = t.lift_points(general_points)
    assert z.shape == (len(general_points), 4)
    np.testing.assert_allclose(z[:, 3], t.paraboloid_scale * (general_points**2).sum(1) + t.paraboloid_shift)
    eq = t.equations
    np.testing.assert_allclose(np.linalg.norm(eq[:, :4], axis=1), 1.0)
    assert (eq[:, 3] < 0).all() and (s.equations[:, 3] < 0).all()
    # every vertex of a simplex is on its hyperplane
    own = np.einsum("ijk,ik->ij", z[t.simplices], eq[:, :4]) + eq[:, 4:5]
    assert np.abs(own).max() < 1e-9
    # the sign of plane_distance (inside/outside each circumsphere) matches scipy's
    smap = vertex_set_index(s.simplices)
    order = [smap[frozenset(map(int, x))] for x in t.simplices]
    rng = np.random.default_rng(9)
    q = general_points.min(0) + rng.random((20, 3)) * np.ptp(general_points, 0)
    mine = t.plane_distance(q)
    theirs = s.plane_distance(q)[..., order]
    assert mine.shape == (20, t.nsimplex)
    big = np.abs(theirs) > 1e-9
    assert (np.sign(mine[big]) == np.sign(theirs[big])).all()
    assert t.plane_distance(q[0]).shape == (t.nsimplex,)


def test_duplicates_coplanar_like_scipy():
    rng = np.random.default_rng(11)
    p = rng.random((80, 3))
    q = np.vstack([p, p[[3, 17, 3]]])
    t, s = both(q)
    # tetflip keeps the first occurrence; qhull may keep another copy
    first = {tuple(x): i for i, x in reversed(list(enumerate(q.tolist())))}
    canon = np.array([first[tuple(x)] for x in q.tolist()])
    assert set(vertex_set_index(t.simplices)) == set(vertex_set_index(canon[s.simplices]))
    cp = t.coplanar
    assert cp.dtype == np.intc and cp.shape == s.coplanar.shape == (3, 3)
    np.testing.assert_array_equal(cp[:, 0], [80, 81, 82])
    np.testing.assert_array_equal(cp[:, 2], [3, 17, 3])
    # scipy's rows pair the same coordinates
    np.testing.assert_array_equal(q[s.coplanar[:, 0]], q[s.coplanar[:, 2]])
    for point, simplex, vertex in cp:
        assert vertex in t.simplices[simplex]
        assert t.vertex_to_simplex[point] == simplex
    assert (t.find_simplex(q[-3:]) >= 0).all()


def test_incremental_add_points_and_close():
    rng = np.random.default_rng(12)
    p = rng.random((100, 3))
    t = tetflip.Delaunay(p[:60], incremental=True)
    t.add_points(p[60:])
    s = scipy_spatial.Delaunay(p)
    assert t.npoints == 100
    assert set(vertex_set_index(t.simplices)) == set(vertex_set_index(s.simplices))
    assert t.find_simplex(p.mean(0)) >= 0
    t.close()
    with pytest.raises(RuntimeError):
        t.add_points(rng.random((5, 3)))
    with pytest.raises(RuntimeError):
        tetflip.Delaunay(p).add_points(rng.random((5, 3)))


def test_qhull_options_accepted():
    p = np.random.default_rng(13).random((30, 3))
    assert tetflip.Delaunay(p, qhull_options="Qbb Qc Qz").nsimplex > 0
    with pytest.raises(NotImplementedError):
        tetflip.Delaunay(p, furthest_site=True)


def test_add_points_is_incremental_and_matches_a_fresh_triangulation():
    rng = np.random.default_rng(5)
    a, b, c = rng.random((300, 3)), rng.random((200, 3)), rng.random((100, 3)) * 3 - 1
    tri = tetflip.Delaunay(a, incremental=True)
    assert tri._inc is not None
    tri.add_points(b)
    tri.add_points(c)  # partly outside the current hull
    allp = np.concatenate([a, b, c])
    fresh = tetflip.Delaunay(allp)

    def as_sets(s):
        return sorted(map(tuple, np.sort(s, axis=1)))

    assert as_sets(tri.simplices) == as_sets(fresh.simplices)
    assert tri.npoints == 600 and tetflip.certify(allp, tri.simplices).delaunay
    # A bad batch raises and leaves the triangulation as it was.
    n = tri.nsimplex
    bad = rng.random((3, 3))
    bad[1, 2] = np.nan
    with pytest.raises(ValueError):
        tri.add_points(bad)
    assert tri.nsimplex == n and tri.npoints == 600
