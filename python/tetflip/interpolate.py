"""3-D piecewise-linear interpolation on tetflip's Delaunay triangulation:
drop-ins for :class:`scipy.interpolate.LinearNDInterpolator` and
:func:`scipy.interpolate.griddata` (``method="linear"``) in three dimensions.
"""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np

from ._delaunay import Delaunay, _as_points

__all__ = ["LinearNDInterpolator", "griddata"]


def _coords(args: Any) -> np.ndarray:
    """Points from an (..., 3) array, or from a tuple of 3 arrays broadcast together."""
    if isinstance(args, tuple) and len(args) == 1:
        args = args[0]
    if isinstance(args, tuple):
        if len(args) != 3:
            raise ValueError(f"expected 3 coordinate arrays, got {len(args)}")
        parts = np.broadcast_arrays(*[np.asarray(a) for a in args])
        return np.stack(parts, axis=-1)
    return np.asanyarray(args)


class LinearNDInterpolator:
    """Piecewise-linear interpolant in 3-D (barycentric on Delaunay tetrahedra).

    Parameters
    ----------
    points : array_like, shape (npoints, 3), tuple of 3 arrays, or Delaunay
        Data point coordinates, or a prebuilt :class:`tetflip.Delaunay` (or
        :class:`tetflip.Triangulation`) whose points are the data points.
    values : array_like, shape (npoints, ...)
        Data values: real or complex, any trailing shape.
    fill_value : float or complex, optional
        Value outside the convex hull of the points. Default NaN.
    rescale : bool, optional
        Rescale points to the unit cube before triangulating (not allowed with a
        prebuilt triangulation).

    Attributes
    ----------
    tri : Delaunay
        The triangulation.
    points : ndarray, shape (npoints, 3)
        The data points.
    values : ndarray, shape (npoints, ...)
        The data values.
    fill_value : float or complex
        The value outside the hull.

    Raises
    ------
    ValueError
        Bad shapes (points not (n, 3), values not matching), ``rescale`` with a
        prebuilt triangulation, and every error of :class:`tetflip.Delaunay`.

    Notes
    -----
    The value at ``x`` in tetrahedron ``(a, b, c, d)`` is ``sum_k c_k v_k`` with
    ``c`` the barycentric coordinates of ``x``: exact (up to rounding) for linear
    functions. At a duplicated point the value of its first occurrence is used.

    Examples
    --------
    >>> import numpy as np
    >>> from tetflip.interpolate import LinearNDInterpolator
    >>> pts = np.random.default_rng(1).random((200, 3))
    >>> f = LinearNDInterpolator(pts, pts @ [1.0, 2.0, 3.0])
    >>> bool(np.isclose(f([0.5, 0.5, 0.5]), 3.0))
    True
    """

    def __init__(self, points: Any, values: Any, fill_value: Any = np.nan, rescale: bool = False) -> None:
        if isinstance(points, Delaunay):
            if rescale:
                raise ValueError("rescale is not supported with a prebuilt Delaunay triangulation")
            self.tri = points
            pts = points.points
            self._offset: Optional[np.ndarray] = None
            self._scale: Optional[np.ndarray] = None
        else:
            pts = _as_points(_coords(points))
            if rescale:
                self._offset = np.nanmin(pts, axis=0)
                span = np.nanmax(pts, axis=0) - self._offset
                span[~(span > 0)] = 1.0
                self._scale = span
                tri_pts = (pts - self._offset) / self._scale
            else:
                self._offset = self._scale = None
                tri_pts = pts
            self.tri = Delaunay(tri_pts)
        self.points = pts
        vals = np.asarray(values)
        if vals.ndim == 0 or vals.shape[0] != len(pts):
            raise ValueError(f"values must have shape (npoints, ...) with npoints = {len(pts)}, got {vals.shape}")
        if vals.dtype == object or not (np.issubdtype(vals.dtype, np.number) or vals.dtype == np.bool_):
            raise ValueError(f"values must be numeric, got dtype {vals.dtype}")
        self._is_complex = bool(np.iscomplexobj(vals))
        dt = np.complex128 if self._is_complex else np.float64
        self.values = np.ascontiguousarray(vals, dtype=dt)
        self._trailing: Tuple[int, ...] = self.values.shape[1:]
        self._flat = self.values.reshape(len(pts), -1)
        self.fill_value = fill_value

    def __call__(self, *args: Any) -> np.ndarray:
        """Evaluate the interpolant.

        Parameters
        ----------
        x1, x2, x3 : array_like, or xi : array_like of shape (..., 3)
            Points to evaluate at: three coordinate arrays broadcast together, or one
            array whose last axis has length 3.

        Returns
        -------
        ndarray, shape (...) + values.shape[1:]
            Interpolated values; `fill_value` outside the convex hull.
        """
        xi = np.asarray(_coords(args), dtype=np.float64)
        if xi.ndim == 0 or xi.shape[-1] != 3:
            raise ValueError(f"points must have shape (..., 3), got {xi.shape}")
        lead = xi.shape[:-1]
        q = xi.reshape(-1, 3)
        if self._offset is not None:
            q = (q - self._offset) / self._scale
        s, bary, _ = self.tri._locate(q, bary=True)
        return self._evaluate(s, bary).reshape(lead + self._trailing)

    def _evaluate(self, s: np.ndarray, bary: np.ndarray) -> np.ndarray:
        k = self._flat.shape[1]
        out = np.empty((len(s), k), dtype=self._flat.dtype)
        inside = s >= 0
        out[~inside] = self.fill_value
        if inside.any():
            simp = self.tri.simplices[s[inside]]
            c = bary[inside]
            chunk = max(1, (1 << 22) // max(k, 1))
            idx = np.nonzero(inside)[0]
            for a in range(0, len(idx), chunk):
                v = self._flat[simp[a : a + chunk]]  # (c, 4, k)
                out[idx[a : a + chunk]] = np.einsum("ij,ijk->ik", c[a : a + chunk], v)
        return out


def griddata(
    points: Any,
    values: Any,
    xi: Any,
    method: str = "linear",
    fill_value: Any = np.nan,
    rescale: bool = False,
) -> np.ndarray:
    """Interpolate unstructured 3-D data (a drop-in for scipy's ``griddata``, linear).

    Parameters
    ----------
    points : array_like, shape (n, 3), tuple of 3 arrays, or Delaunay
        Data point coordinates (or a prebuilt triangulation).
    values : array_like, shape (n, ...)
        Data values, real or complex.
    xi : array_like, shape (..., 3), or tuple of 3 arrays
        Points at which to interpolate.
    method : {"linear"}, optional
        Only piecewise-linear interpolation is implemented.
    fill_value : float or complex, optional
        Value outside the convex hull. Default NaN.
    rescale : bool, optional
        Rescale points to the unit cube before triangulating.

    Returns
    -------
    ndarray, shape (...) + values.shape[1:]
        Interpolated values.

    Raises
    ------
    ValueError
        Unknown method, bad shapes or points that cannot be triangulated.
    NotImplementedError
        ``method="nearest"`` or ``"cubic"``.
    """
    if method == "linear":
        return LinearNDInterpolator(points, values, fill_value=fill_value, rescale=rescale)(_coords(xi))
    if method in ("nearest", "cubic"):
        raise NotImplementedError(f"tetflip.interpolate.griddata implements method='linear' only, not {method!r}")
    raise ValueError(f"unknown interpolation method {method!r}")
