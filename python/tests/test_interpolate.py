"""tetflip.interpolate against scipy.interpolate, and exactness for linear functions."""

import numpy as np
import pytest

import tetflip
from tetflip.interpolate import LinearNDInterpolator, griddata

scipy_interpolate = pytest.importorskip("scipy.interpolate")

RNG = np.random.default_rng(31)
PTS = RNG.random((800, 3)) * [2.0, 1.0, 1.0] - [1.0, 0.0, 0.5]
XI = np.vstack([PTS.min(0) + RNG.random((3000, 3)) * np.ptp(PTS, 0), [[5.0, 0, 0], [-3, 0.5, 0]]])


def f(x):
    return np.sin(3 * x[..., 0]) * np.cos(2 * x[..., 1]) + x[..., 2] ** 2


def test_agrees_with_scipy_to_1e12():
    vals = f(PTS)
    mine = LinearNDInterpolator(PTS, vals)(XI)
    theirs = scipy_interpolate.LinearNDInterpolator(PTS, vals)(XI)
    assert mine.shape == theirs.shape == (len(XI),)
    np.testing.assert_array_equal(np.isnan(mine), np.isnan(theirs))
    ok = ~np.isnan(mine)
    assert ok.sum() > 1000 and np.isnan(mine[-2:]).all()
    np.testing.assert_allclose(mine[ok], theirs[ok], rtol=0, atol=1e-12)


def test_trailing_shape_complex_and_fill():
    vals = f(PTS)[:, None, None] * np.arange(1, 7).reshape(2, 3) + 1j * PTS[:, :1, None]
    mine = LinearNDInterpolator(PTS, vals, fill_value=-7 + 1j)(XI)
    theirs = scipy_interpolate.LinearNDInterpolator(PTS, vals, fill_value=-7 + 1j)(XI)
    assert mine.shape == theirs.shape == (len(XI), 2, 3)
    assert mine.dtype == np.complex128
    np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-12)
    assert (mine[-1] == -7 + 1j).all()


def test_prebuilt_delaunay_and_coordinate_tuple():
    tri = tetflip.Delaunay(PTS)
    vals = f(PTS)
    ip = LinearNDInterpolator(tri, vals)
    assert ip.tri is tri
    x, y, z = XI[:50].T
    np.testing.assert_array_equal(ip(x, y, z), ip(XI[:50]))
    grid = np.meshgrid(np.linspace(-0.5, 0.5, 4), np.linspace(0.2, 0.8, 5), np.linspace(-0.2, 0.2, 3))
    assert ip(*grid).shape == (5, 4, 3)
    theirs = scipy_interpolate.LinearNDInterpolator(PTS, vals)(*grid)
    np.testing.assert_allclose(ip(*grid), theirs, atol=1e-12)
    with pytest.raises(ValueError):
        LinearNDInterpolator(tri, vals, rescale=True)


def test_griddata_like_scipy():
    vals = f(PTS)
    mine = griddata(PTS, vals, XI)
    theirs = scipy_interpolate.griddata(PTS, vals, XI, method="linear")
    np.testing.assert_allclose(mine, theirs, atol=1e-12)
    mine = griddata(PTS, vals, XI[:100], rescale=True, fill_value=0.0)
    theirs = scipy_interpolate.griddata(PTS, vals, XI[:100], method="linear", rescale=True, fill_value=0.0)
    np.testing.assert_allclose(mine, theirs, atol=1e-12)
    with pytest.raises(ValueError):
        griddata(PTS, vals, XI, method="spline")
    with pytest.raises(NotImplementedError):
        griddata(PTS, vals, XI, method="nearest")


@pytest.mark.parametrize("points", ["random", "grid"])
def test_exact_for_linear_functions(points):
    if points == "random":
        p = PTS
    else:
        p = np.stack(np.meshgrid(*[np.arange(6.0)] * 3, indexing="ij"), -1).reshape(-1, 3) / 5
    a, b = np.array([1.5, -2.0, 0.25]), 3.0
    vals = np.c_[p @ a + b, -(p @ a), np.ones(len(p))]
    q = p.min(0) + RNG.random((5000, 3)) * np.ptp(p, 0)
    out = LinearNDInterpolator(p, vals)(q)
    inside = ~np.isnan(out[:, 0])
    assert inside.sum() > 1000
    np.testing.assert_allclose(out[inside, 0], q[inside] @ a + b, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[inside, 1], -(q[inside] @ a), rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[inside, 2], 1.0, rtol=0, atol=1e-12)
    # at the data points themselves, the data
    np.testing.assert_allclose(LinearNDInterpolator(p, vals)(p), vals, rtol=0, atol=1e-12)


def test_bad_values():
    with pytest.raises(ValueError):
        LinearNDInterpolator(PTS, np.zeros(len(PTS) - 1))
    with pytest.raises(ValueError):
        LinearNDInterpolator(PTS, np.array(["a"] * len(PTS)))
    ip = LinearNDInterpolator(PTS, f(PTS))
    with pytest.raises(ValueError):
        ip(np.zeros((4, 2)))
