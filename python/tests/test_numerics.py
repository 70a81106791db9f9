"""Numerical accuracy: the lifted paraboloid (scale, shift, equations, plane_distance)
and the barycentric transforms, on general input against scipy and on the hard cases
(nearly co-spherical points, nearly flat tetrahedra) against exact arithmetic."""

from fractions import Fraction

import numpy as np
import pytest

scipy_spatial = pytest.importorskip("scipy.spatial")

from conftest import vertex_set_index  # noqa: E402

import tetflip  # noqa: E402


def sphere_points(n=200, seed=0):
    """`n` random points normalised onto the unit sphere: co-spherical up to rounding."""
    p = np.random.default_rng(seed).normal(size=(n, 3))
    return p / np.linalg.norm(p, axis=1)[:, None]


def perturbed_grid(k=11, seed=1):
    """A k**3 integer grid with every coordinate moved by up to 2 ulp: thousands of
    nearly flat Delaunay tetrahedra (volume ~1e-14)."""
    g = np.stack(np.meshgrid(*[np.arange(float(k))] * 3, indexing="ij"), -1).reshape(-1, 3)
    rng = np.random.default_rng(seed)
    return g + rng.integers(-2, 3, g.shape) * np.spacing(g + 1.0)


def scipy_order(t, s):
    """For each of tetflip's simplices, the index of scipy's with the same vertices."""
    smap = vertex_set_index(s.simplices)
    return np.array([smap[frozenset(map(int, x))] for x in t.simplices])


def barycentric(tri, simplex, x):
    """Barycentric coordinates (m, 4) of points x (m, 3) in tri.simplices[simplex] from
    tri.transform, keyed by vertex: returns (vertices (m, 4), coordinates (m, 4))."""
    T = tri.transform[simplex]
    c = np.einsum("ijk,ik->ij", T[:, :3], x - T[:, 3])
    return tri.simplices[simplex], np.c_[c, 1 - c.sum(1)]


# -- the lifted paraboloid -------------------------------------------------------------


@pytest.mark.parametrize(
    "points",
    [
        sphere_points(),
        np.random.default_rng(2).random((300, 3)),
        np.random.default_rng(3).normal(size=(500, 3)) * 1e3 + [5e3, 0, -2e3],
        perturbed_grid(5),
    ],
    ids=["sphere", "uniform", "normal-offset", "grid"],
)
def test_paraboloid_scale_shift_match_scipy(points):
    t, s = tetflip.Delaunay(points), scipy_spatial.Delaunay(points)
    assert t.paraboloid_scale == pytest.approx(s.paraboloid_scale, rel=1e-12)
    assert t.paraboloid_shift == pytest.approx(s.paraboloid_shift, rel=1e-12)


def test_paraboloid_scale_shift_match_scipy_general(general_points):
    test_paraboloid_scale_shift_match_scipy(general_points)


def test_equations_and_plane_distance_match_scipy(general_points):
    t, s = tetflip.Delaunay(general_points), scipy_spatial.Delaunay(general_points)
    order = scipy_order(t, s)
    eq, seq = t.equations, s.equations[order]
    np.testing.assert_allclose(np.linalg.norm(eq[:, :4], axis=1), 1.0, rtol=1e-14)
    assert (eq[:, 3] < 0).all()
    np.testing.assert_allclose(eq, seq, rtol=0, atol=1e-10)
    rng = np.random.default_rng(4)
    lo, hi = general_points.min(0), general_points.max(0)
    q = lo - 0.2 * (hi - lo) + rng.random((50, 3)) * 1.4 * (hi - lo)
    np.testing.assert_allclose(t.plane_distance(q), s.plane_distance(q)[:, order], rtol=0, atol=1e-10)
    np.testing.assert_allclose(t.lift_points(q), s.lift_points(q), rtol=1e-14, atol=1e-14)


def exact_unit_normals(points, simplices, scale):
    """The unit normals (normal[3] < 0) of the hyperplanes through the exactly lifted
    vertices, (x, scale * |x|**2), from exact rational arithmetic."""
    s = Fraction(scale)
    out = []
    for simp in simplices:
        x = [[Fraction(v) for v in points[i]] for i in simp]
        r = x[3]
        rows = [[a - b for a, b in zip(xj, r)] + [s * (sum(a * a for a in xj) - sum(b * b for b in r))] for xj in x[:3]]
        n = []
        for i in range(4):
            m = [[row[j] for j in range(4) if j != i] for row in rows]
            det = (
                m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
            )
            n.append(-det if i % 2 else det)
        v = np.array([float(d) for d in n])
        v /= np.linalg.norm(v)
        out.append(-v if v[3] > 0 else v)
    return np.array(out)


def test_equations_near_cospherical():
    # Before: paraboloid_scale ~1e15 blew the rounding noise of |x|**2 up to O(1):
    # normals off by O(1), rows [0, 0, 0, -1, 0.5], input points "inside" the
    # circumspheres of Delaunay tetrahedra by O(1).
    p = sphere_points()
    t, s = tetflip.Delaunay(p), scipy_spatial.Delaunay(p)
    assert t.paraboloid_scale == pytest.approx(s.paraboloid_scale, rel=1e-12)
    eq = t.equations
    assert np.isfinite(eq).all()
    np.testing.assert_allclose(np.linalg.norm(eq[:, :4], axis=1), 1.0, rtol=1e-14)
    assert (eq[:, 3] < 0).all()
    assert not (eq[:, :3] == 0).all(axis=1).any(), "degenerate rows [0, 0, 0, -1, c]"
    # The hyperplanes of the exactly lifted vertices (nearly horizontal: the points
    # are co-spherical up to rounding, the normals' first 3 components ~1e-15..1e-10).
    exact = exact_unit_normals(p, t.simplices, t.paraboloid_scale)
    np.testing.assert_allclose(eq[:, :4], exact, rtol=0, atol=1e-9)
    # Every input point is on or above the lower hull: on its own simplices' planes
    # and on or above the others' (plane_distance <= 0: no point inside a Delaunay
    # circumsphere), up to rounding.
    d = t.plane_distance(p)  # (npoints, nsimplex)
    own = np.zeros(d.shape, dtype=bool)
    own[t.simplices, np.arange(t.nsimplex)[:, None]] = True
    assert np.abs(d[own]).max() < 1e-12
    assert d[~own].max() < 1e-10
    # plane_distance tells inside from outside of the circumspheres (~ the unit sphere).
    assert (t.plane_distance(0.9 * p) > 0.1).all()
    assert (t.plane_distance(1.1 * p) < -0.1).all()


# -- barycentric transforms ------------------------------------------------------------


def test_transform_of_slivers_is_accurate_or_nan():
    # Before: ~1000 of the ~8500 transforms NaN, and some finite ones wrong by up to
    # 6% (diagonal slivers passing the rcond estimate). After: NaN only where no
    # double-precision matrix can give 1e-10 accuracy (~50 diagonal slivers), every
    # finite one accurate.
    g = perturbed_grid()
    tri = tetflip.Delaunay(g)
    T = tri.transform
    fin = np.isfinite(T).all(axis=(1, 2))
    assert fin.sum() >= 0.99 * tri.nsimplex
    assert ((~fin) == np.isnan(T).all(axis=(1, 2))).all()  # NaN rows, as scipy's
    P = g[tri.simplices][fin]  # (m, 4, 3)
    Tf = T[fin]
    # The vertices (points of the tetrahedron given exactly) map to unit vectors.
    V = np.einsum("ijk,iak->iaj", Tf[:, :3], P - Tf[:, None, 3])
    V = np.concatenate([V, 1 - V.sum(2, keepdims=True)], 2)
    assert np.abs(V - np.eye(4)).max() < 1e-8
    # The centroid maps to 1/4. Its offset from the last vertex is formed from the
    # differences p_j - p_3 (nearly exact): the centroid rounded to absolute
    # coordinates is another point, which for a sliver 4 ulp thick may even lie
    # outside it, so its exact coordinates are not 1/4.
    d = (P[:, :3] - Tf[:, None, 3]).sum(1) / 4
    c = np.einsum("ijk,ik->ij", Tf[:, :3], d)
    c = np.c_[c, 1 - c.sum(1)]
    assert np.abs(c - 0.25).max() < 1e-8


def test_transform_matches_scipy(general_points):
    t, s = tetflip.Delaunay(general_points), scipy_spatial.Delaunay(general_points)
    order = scipy_order(t, s)
    assert np.isfinite(t.transform).all() and np.isfinite(s.transform).all()
    rng = np.random.default_rng(8)
    lo, hi = general_points.min(0), general_points.max(0)
    idx = np.arange(t.nsimplex)
    for _ in range(5):
        x = lo + rng.random((t.nsimplex, 3)) * (hi - lo)  # one query point per simplex
        tv, tc = barycentric(t, idx, x)
        sv, sc = barycentric(s, order, x)
        # scipy's vertex order differs: compare the coordinates vertex by vertex.
        perm = np.argmax(sv[:, None, :] == tv[:, :, None], axis=2)  # tv[i, a] == sv[i, perm[i, a]]
        sc = np.take_along_axis(sc, perm, axis=1)
        scale = np.maximum(1.0, np.abs(sc).max(1, keepdims=True))
        np.testing.assert_allclose(tc / scale, sc / scale, rtol=0, atol=1e-9)
