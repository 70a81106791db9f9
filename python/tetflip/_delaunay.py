"""`Delaunay` (scipy-compatible) and `Triangulation` (tetflip's extras)."""

from __future__ import annotations

import numbers
import os
from dataclasses import dataclass, field
from typing import Any, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _progress, _tetflip
from ._tetflip import TriangulationError

__all__ = [
    "Delaunay",
    "Triangulation",
    "Stats",
    "Certificate",
    "NlontConfiguration",
    "triangulate",
    "certify",
    "TriangulationError",
]

ALGORITHMS = ("fast", "trsph1", "trsph2", "trsph3", "fast-flips")
TIES = ("auto", "strict", "pull")
CRITERIA = ("sphere", "solid-angle")

#: Default tolerance of :meth:`Delaunay.find_simplex`, in barycentric coordinates
#: (the same order as scipy's: 100 machine epsilons).
DEFAULT_TOL = 100 * np.finfo(np.float64).eps

# Faces opposite vertex k of a positively oriented tetrahedron, listed
# counter-clockwise seen from outside the tetrahedron.
_OUTWARD_FACES = np.array([[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]], dtype=np.intp)


def _index_dtype(count: int) -> type:
    """`numpy.intc` (scipy's index type) unless `count` needs 64 bits."""
    return np.intc if count <= np.iinfo(np.intc).max else np.int64


def _as_index(a: np.ndarray, count: int) -> np.ndarray:
    dt = _index_dtype(count)
    return a if a.dtype == dt else a.astype(dt)


def _check_workers(workers: Any) -> int:
    """scipy's ``workers``: -1 (one thread per core) or a count of at least 1."""
    if isinstance(workers, bool) or not isinstance(workers, numbers.Integral):
        raise TypeError(f"workers must be an integer, got {workers!r}")
    workers = int(workers)
    if workers != -1 and workers < 1:
        raise ValueError(f"workers must be -1 (all cores) or at least 1, got {workers}")
    return workers


def _as_points(points: Any, name: str = "points") -> np.ndarray:
    """Validate and convert to a C-contiguous (n, 3) float64 array (no copy if it is one)."""
    try:
        arr = np.asarray(points)
    except ValueError as e:  # ragged nested sequences
        raise ValueError(f"{name} must be an array of shape (n, 3): {e}") from None
    if (
        arr.dtype == object
        or np.iscomplexobj(arr)
        or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == np.bool_)
    ):
        raise ValueError(f"{name} must be a real numeric array of shape (n, 3), got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must have shape (n, 3) (tetflip is 3-D only), got {arr.shape}")
    if arr.shape[0] == 0:
        raise ValueError(f"{name} is empty: need at least 4 points")
    if arr.shape[0] > _tetflip.MAX_POINTS:
        # Before the copy below: a clear error, not an allocation of n * 24 bytes.
        raise TriangulationError(
            f"{arr.shape[0]} points is more than the {_tetflip.MAX_POINTS} a triangulation can have"
        )
    return np.ascontiguousarray(arr, dtype=np.float64)


def _as_query(xi: Any) -> Tuple[np.ndarray, Tuple[int, ...]]:
    """(k, 3) float64 queries and the leading shape to restore."""
    arr = np.asarray(xi, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ValueError(f"query points must have shape (..., 3), got {arr.shape}")
    lead = arr.shape[:-1]
    return np.ascontiguousarray(arr.reshape(-1, 3)), lead


@dataclass(frozen=True)
class Stats:
    """The counters of the paper (section 7) for one construction.

    Attributes
    ----------
    algorithm : str
        The paper's name of what ran (``"trsph1"``, ``"trmmsa2"``, ``"improve-solid-angle"``...).
    n_input, n_vertices, n_duplicates : int
        Input points, distinct points, and points merged into an earlier identical one.
    ntet, nfac, nbfc : int
        NTET, NFAC, NBFC: tetrahedra, faces, boundary faces.
    lop, ltp, ntf : int
        Faces found locally optimal (LOP), transformations applied (LTP), faces
        non-locally optimal and non-transformable (NTF).
    flips23, flips32, flips22, flips44 : int
        LTP broken down by kind of flip.
    nsweep : int
        Faces re-pushed by the final sweep.
    tinit, tim : float
        Seconds for the initial triangulation (TInit) and the whole construction (TIM).
    tsweep : float
        Of TIM, seconds of the final sweep (the paper's algorithms; 0 for the fast engine).
    """

    algorithm: str
    n_input: int
    n_vertices: int
    n_duplicates: int
    ntet: int
    nfac: int
    nbfc: int
    lop: int
    ltp: int
    ntf: int
    flips23: int
    flips32: int
    flips22: int
    flips44: int
    nsweep: int
    tinit: float
    tim: float
    tsweep: float


@dataclass(frozen=True)
class NlontConfiguration:
    """A NLONT-configuration ``abc|de`` of the paper (Definitions 4 and 6).

    Attributes
    ----------
    a, b, c, d, e : int
        Point indices: interior face ``abc`` of tetrahedra ``abcd`` and ``abce``.
    coplanar : bool
        ``True`` for Definition 6 (``a, b, d, e`` co-planar), ``False`` for Definition 4.
    """

    a: int
    b: int
    c: int
    d: int
    e: int
    coplanar: bool


@dataclass(frozen=True)
class Certificate:
    """The exact certificate of a triangulation (see :func:`certify`).

    Attributes
    ----------
    valid : bool
        The tetrahedra form a valid triangulation of the convex hull of the points
        (every tetrahedron positively oriented, faces matched, a closed convex
        boundary, every distinct point a vertex), checked with exact arithmetic.
    delaunay : bool
        Valid and every interior face locally optimal (empty circumsphere), hence
        Delaunay by Theorem 1 of the paper.
    pseudo_locally_optimal : bool
        Valid and no non-locally-optimal face transformable (Definition 3).
    errors : list of str
        Validity violations (at most 20 listed).
    n_points, n_vertices, ntet, nfac, nbfc, n_interior_faces : int
        Sizes.
    non_locally_optimal, transformable_non_locally_optimal : int
        Interior faces failing the sphere test, and those of them that are transformable.
    nlont : list of NlontConfiguration
        The NLONT-configurations.
    reoriented : int
        How many input tetrahedra had to be swapped to positive orientation first
        (0 for tetflip's own output; scipy's simplices have no fixed orientation).
    """

    valid: bool
    delaunay: bool
    pseudo_locally_optimal: bool
    errors: List[str]
    n_points: int
    n_vertices: int
    ntet: int
    nfac: int
    nbfc: int
    n_interior_faces: int
    non_locally_optimal: int
    transformable_non_locally_optimal: int
    nlont: List[NlontConfiguration] = field(default_factory=list)
    reoriented: int = 0

    def __bool__(self) -> bool:
        return self.valid and self.delaunay


def certify(points: Any, simplices: Any) -> Certificate:
    """Certify any tetrahedral mesh of `points` exactly (not only tetflip's).

    Parameters
    ----------
    points : array_like, shape (n, 3)
        The point set.
    simplices : array_like of int, shape (m, 4)
        Tetrahedra as indices into `points`, in any orientation (negatively
        oriented ones are swapped first; flat ones make the mesh invalid).

    Returns
    -------
    Certificate
        ``valid`` and ``delaunay`` tell whether the mesh is a valid triangulation of
        the convex hull of the points and whether it is Delaunay.

    Raises
    ------
    ValueError
        If the shapes are wrong or an index is out of range.

    Examples
    --------
    >>> import numpy as np, tetflip
    >>> pts = np.random.default_rng(0).random((50, 3))
    >>> tri = tetflip.Delaunay(pts)
    >>> tetflip.certify(pts, tri.simplices).delaunay
    True
    """
    pts = _as_points(points)
    s = np.asarray(simplices)
    if s.ndim != 2 or s.shape[1] != 4:
        raise ValueError(f"simplices must have shape (m, 4), got {s.shape}")
    if s.size and (s.min() < 0 or s.max() >= len(pts)):
        raise ValueError("simplices name points that do not exist")
    s = np.array(s, dtype=np.int32, order="C")
    sign = _tetflip.orientations(pts, s)
    neg = sign < 0
    s[neg, 2], s[neg, 3] = s[neg, 3].copy(), s[neg, 2].copy()
    d = _tetflip.certify(pts, s)
    d["nlont"] = [NlontConfiguration(*n) for n in d["nlont"]]
    return Certificate(reoriented=int(neg.sum()), **d)


def _run(
    points: np.ndarray,
    algorithm: str,
    criterion: str,
    ties: str,
    seed: Optional[int],
    workers: int,
    progress: _progress.Progress,
) -> Any:
    """The native construction, with a progress bar or callback when asked."""
    update, close = _progress.bar(progress, len(points), "triangulating")
    out = _tetflip.triangulate(points, algorithm, criterion, ties, seed, workers, update)
    close()
    return out


class Delaunay:
    """Delaunay tetrahedralization of a 3-D point set: a drop-in for
    :class:`scipy.spatial.Delaunay` in three dimensions.

    Computed by face flips (B. Joe, 1989) with exact predicates, so that grids,
    co-spherical and co-planar sets and duplicate points are ordinary input and
    the result is always a valid Delaunay triangulation.

    Parameters
    ----------
    points : array_like, shape (npoints, 3)
        Coordinates of the points.
    furthest_site : bool, optional
        Not supported (must be ``False``); accepted for signature compatibility.
    incremental : bool, optional
        Allow :meth:`add_points`, which inserts new points into the existing
        triangulation (the fast engine is kept between calls; indices stay stable).
    qhull_options : str, optional
        Accepted for compatibility with scipy and ignored (there is no qhull).
    ties : {"auto", "strict", "pull"}, optional (keyword only)
        Which Delaunay triangulation of co-spherical points is built (see
        :func:`triangulate`).
    seed : int, optional (keyword only)
        Seed of the random insertion order (BRIO rounds) and the walk.
    workers : int, optional (keyword only)
        Threads (scipy's name): -1, the default, one per core, or a count. Every
        count of 2 or more gives the same simplices in the same order (with
        ``ties="pull"``, the same set, perhaps in another order); 1 runs
        the sequential engine, whose simplices are the same set wherever the
        Delaunay triangulation is unique (general position, or ``ties="pull"``).
    progress : bool or callable, optional (keyword only)
        ``True`` shows a progress bar on stderr while the points are inserted
        (tqdm's if it is installed, else one in its style); a callable is called as
        ``progress(done, total)`` about ten times a second instead. Not used by
        ``incremental=True``'s engine.

    Attributes
    ----------
    points : ndarray of double, shape (npoints, 3)
        The input points (the same array when it already was C-contiguous float64).
    simplices : ndarray of ints, shape (nsimplex, 4)
        Indices of the points forming each tetrahedron. **Every tetrahedron is
        positively oriented**: for ``(a, b, c, d)``, ``det[b - a, c - a, d - a] > 0``
        (``d`` on the side of ``abc`` towards which ``(b - a) x (c - a)`` points; VTK's
        convention). scipy's simplices have no fixed orientation.
    neighbors : ndarray of ints, shape (nsimplex, 4)
        ``neighbors[i, k]`` is the tetrahedron opposite ``simplices[i, k]``, -1 on the hull.
    equations : ndarray of double, shape (nsimplex, 5)
        ``[normal, offset]`` of each tetrahedron's hyperplane on the lifted paraboloid
        (unit normal pointing away from the lower hull, i.e. its last component < 0),
        through the vertices lifted with exact ``|x|**2`` (formed from differences, so
        that nearly co-spherical points keep their accuracy).
    paraboloid_scale, paraboloid_shift : float
        The lift is ``z = paraboloid_scale * |x|**2 + paraboloid_shift``, with scipy's
        values (qhull's ``Qbb`` with ``Qz``: ``z`` runs from 0 at ``min |x|**2`` to
        ``max |coordinate|`` at ``1.1 * max |x|**2``).
    transform : ndarray of double, shape (nsimplex, 4, 3)
        Affine transform to barycentric coordinates: for ``T = transform[i]``,
        ``c = T[:3] @ (x - T[3])`` and the last coordinate is ``1 - c.sum()``.
        Computed from the exact differences of the vertices (double-double where
        needed) and certified: for every point ``x`` of the tetrahedron the four
        coordinates are within ``1e-10`` of the exact ones. NaN rows where no
        double-precision transform is that accurate (nearly flat tetrahedra whose
        thickness is a few ulps of their extent).
    vertex_to_simplex : ndarray of ints, shape (npoints,)
        A tetrahedron containing each point as a vertex (for a duplicate point, one
        containing the point it duplicates).
    convex_hull : ndarray of ints, shape (nfaces, 3)
        Hull triangles, each counter-clockwise seen from outside.
    coplanar : ndarray of ints, shape (ncoplanar, 3)
        Points left out of the triangulation, as scipy's rows ``[point, simplex,
        vertex]``: in tetflip exactly the duplicate points, each with the vertex it
        duplicates and a tetrahedron containing that vertex.
    vertex_neighbor_vertices : tuple of two ndarrays of ints, (indptr, indices)
        The vertices joined to vertex ``k`` by an edge are
        ``indices[indptr[k]:indptr[k+1]]`` (in increasing order).
    nsimplex, npoints : int
        Number of tetrahedra and of input points.
    ndim : int
        Always 3.
    min_bound, max_bound : ndarray of double, shape (3,)
        Bounding box of the points.
    furthest_site : bool
        Always ``False``.

    Raises
    ------
    ValueError
        Wrong shape (not ``(n, 3)``), empty or non-numeric input.
    TriangulationError
        (a subclass of ``ValueError``) non-finite coordinates, fewer than 4 distinct
        points, all points collinear or co-planar, or coordinates out of the range in
        which the predicates are exact.

    Notes
    -----
    Indices are ``numpy.intc`` as in scipy (64-bit only if the counts need it).
    The GIL is released while triangulating.

    Examples
    --------
    >>> import numpy as np
    >>> from tetflip import Delaunay
    >>> pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1.5]], float)
    >>> tri = Delaunay(pts)
    >>> tri.nsimplex
    2
    >>> bool(tri.find_simplex([0.1, 0.1, 0.1]) >= 0)
    True
    """

    _algorithm = "fast"
    _criterion = "sphere"
    _ties = "auto"
    _seed: Optional[int] = None
    _workers = -1
    _engine_lost = False

    def __init__(
        self,
        points: Any,
        furthest_site: bool = False,
        incremental: bool = False,
        qhull_options: Optional[str] = None,
        *,
        ties: Optional[str] = None,
        seed: Optional[int] = None,
        workers: int = -1,
        progress: _progress.Progress = False,
    ) -> None:
        self._progress = progress
        if ties is not None:
            if ties not in TIES:
                raise ValueError(f"unknown ties {ties!r}; use one of {TIES}")
            self._ties = ties
        if seed is not None:
            self._seed = int(seed)
        self._workers = _check_workers(workers)
        if furthest_site:
            raise NotImplementedError("furthest-site Delaunay triangulations are not supported by tetflip")
        self._incremental = bool(incremental)
        self._closed = False
        self._set_points(_as_points(points))
        self._build()

    # -- construction ------------------------------------------------------

    def _set_points(self, pts: np.ndarray) -> None:
        self._points = pts
        self._reset_cache()

    def _reset_cache(self) -> None:
        self._transform: Optional[np.ndarray] = None
        self._vertex_to_simplex: Optional[np.ndarray] = None
        self._convex_hull: Optional[np.ndarray] = None
        self._vnv: Optional[Tuple[np.ndarray, np.ndarray]] = None
        self._equations: Optional[np.ndarray] = None
        self._locator: Any = None

    def _build(self) -> None:
        self._inc: Any = None
        if self._incremental and self._algorithm == "fast" and self._criterion == "sphere":
            # Keep the engine: add_points then inserts into the existing triangulation.
            self._inc = _tetflip.Incremental(self._points, self._ties, self._seed, self._workers)
            s, n, v, st = self._inc.result()
        else:
            s, n, v, st = _run(
                self._points, self._algorithm, self._criterion, self._ties, self._seed, self._workers, self._progress
            )
        self._install(s, n, v, st)

    def _install(self, simplices: np.ndarray, neighbors: np.ndarray, vertex_of: np.ndarray, stats: dict) -> None:
        self._reset_cache()
        npts = len(self._points)
        self._simplices = _as_index(simplices, npts)
        self._neighbors = _as_index(neighbors, len(simplices))
        self._vertex_of = vertex_of
        self._stats = Stats(**stats)
        self._compute_paraboloid()

    def _compute_paraboloid(self) -> None:
        # As scipy (qhull options "Qbb Qz"): qhull lifts each point to |x|**2, adds the
        # point at infinity "Qz" (the mean of the points, lifted to 1.1 * max |x|**2),
        # and "Qbb" scales the lifted coordinate from [low, high] = [min |x|**2,
        # 1.1 * max |x|**2] to [0, m], m the largest absolute input coordinate.
        # (Scaling to [min, max] of the input points alone blows up the rounding
        # noise of |x|**2 when the points are nearly co-spherical.)
        p = self._points
        sq = np.einsum("ij,ij->i", p, p)
        low = float(sq.min())
        high = float(sq.max()) * 1.1
        m = float(np.abs(p).max())
        scale = m / (high - low) if high > low else float("nan")
        if np.isfinite(scale) and scale > 0 and np.isfinite(-low * scale):
            self._scale = scale
            self._shift = -low * scale
        else:  # no finite scale (|x|**2 overflows): lift unscaled
            self._scale, self._shift = 1.0, 0.0

    # -- scipy attributes ------------------------------------------------------

    @property
    def points(self) -> np.ndarray:
        """Coordinates of the input points, shape (npoints, 3)."""
        return self._points

    @property
    def simplices(self) -> np.ndarray:
        """Positively oriented tetrahedra (point indices), shape (nsimplex, 4)."""
        return self._simplices

    @property
    def neighbors(self) -> np.ndarray:
        """Neighbour tetrahedra, ``[i, k]`` opposite vertex ``k``; -1 on the hull."""
        return self._neighbors

    @property
    def nsimplex(self) -> int:
        """Number of tetrahedra."""
        return int(self._simplices.shape[0])

    @property
    def npoints(self) -> int:
        """Number of input points (duplicates included)."""
        return int(self._points.shape[0])

    @property
    def ndim(self) -> int:
        """Dimension of the points: always 3."""
        return 3

    @property
    def furthest_site(self) -> bool:
        """Always ``False`` (furthest-site triangulations are not supported)."""
        return False

    @property
    def min_bound(self) -> np.ndarray:
        """Minimum of the points along each axis."""
        return self._points.min(axis=0)

    @property
    def max_bound(self) -> np.ndarray:
        """Maximum of the points along each axis."""
        return self._points.max(axis=0)

    @property
    def paraboloid_scale(self) -> float:
        """Scale of the lifted coordinate (see :meth:`lift_points`)."""
        return self._scale

    @property
    def paraboloid_shift(self) -> float:
        """Shift of the lifted coordinate (see :meth:`lift_points`)."""
        return self._shift

    @property
    def transform(self) -> np.ndarray:
        """Barycentric transforms, shape (nsimplex, 4, 3) (computed on first use)."""
        if self._transform is None:
            self._transform = _tetflip.transform(self._points, self._simplices_i32())
        return self._transform

    @property
    def vertex_to_simplex(self) -> np.ndarray:
        """For each point, a tetrahedron it is a vertex of (computed on first use)."""
        if self._vertex_to_simplex is None:
            m = self.nsimplex
            v2s = np.full(self.npoints, -1, dtype=_index_dtype(m))
            v2s[self._simplices.ravel()] = np.repeat(np.arange(m, dtype=v2s.dtype), 4)
            dup = self._duplicates()
            if dup.size:
                v2s[dup] = v2s[self._vertex_of[dup]]
            self._vertex_to_simplex = v2s
        return self._vertex_to_simplex

    @property
    def convex_hull(self) -> np.ndarray:
        """Hull triangles (point indices), outward oriented, shape (nfaces, 3)."""
        if self._convex_hull is None:
            t, k = np.nonzero(self._neighbors == -1)
            faces = self._simplices[t[:, None], _OUTWARD_FACES[k]]
            self._convex_hull = np.ascontiguousarray(faces, dtype=self._simplices.dtype)
        return self._convex_hull

    @property
    def coplanar(self) -> np.ndarray:
        """Points not in the triangulation: rows ``[point, simplex, vertex]`` (the duplicates)."""
        dup = self._duplicates()
        dt = _index_dtype(max(self.npoints, self.nsimplex))
        out = np.empty((dup.size, 3), dtype=dt)
        if dup.size:
            rep = self._vertex_of[dup]
            out[:, 0] = dup
            out[:, 1] = self.vertex_to_simplex[rep]
            out[:, 2] = rep
        return out

    @property
    def vertex_neighbor_vertices(self) -> Tuple[np.ndarray, np.ndarray]:
        """``(indptr, indices)``: neighbours of vertex k are ``indices[indptr[k]:indptr[k+1]]``."""
        if self._vnv is None:
            ip, ix = _tetflip.vertex_neighbor_vertices(self.npoints, self._simplices_i32())
            self._vnv = (_as_index(ip, len(ix)), _as_index(ix, self.npoints))
        return self._vnv

    @property
    def equations(self) -> np.ndarray:
        """Hyperplanes ``[normal (4), offset]`` of the lifted tetrahedra, shape (nsimplex, 5)."""
        if self._equations is None:
            self._equations = self._compute_equations()
        return self._equations

    def _compute_equations(self) -> np.ndarray:
        # The hyperplane through the 4 lifted vertices, formed relative to the last
        # vertex r: rows [x_j - r, z_j - z_r], where the lifted differences are
        # scale * (x_j - r) . (x_j + r), not differences of two rounded lifts (which
        # cancel catastrophically when the points are nearly co-spherical). The normal
        # is the 4-D cross product of the 3 rows (cofactors), normalised to unit
        # length and pointing away from the lower hull (normal[3] < 0), as scipy's.
        p = self._points
        eq = np.empty((self.nsimplex, 5))
        chunk = 1 << 18
        for a in range(0, self.nsimplex, chunk):
            s = self._simplices[a : a + chunk]
            x = p[s]  # (c, 4, 3)
            r = x[:, 3]
            d = np.empty((len(s), 3, 4))
            d[:, :, :3] = x[:, :3] - r[:, None, :]
            d[:, :, 3] = self._scale * np.einsum("ijk,ijk->ij", d[:, :, :3], x[:, :3] + r[:, None, :])
            normal = np.empty((len(s), 4))
            for i in range(4):
                c = [j for j in range(4) if j != i]
                m = d[:, :, c]  # (c, 3, 3)
                det = (
                    m[:, 0, 0] * (m[:, 1, 1] * m[:, 2, 2] - m[:, 1, 2] * m[:, 2, 1])
                    - m[:, 0, 1] * (m[:, 1, 0] * m[:, 2, 2] - m[:, 1, 2] * m[:, 2, 0])
                    + m[:, 0, 2] * (m[:, 1, 0] * m[:, 2, 1] - m[:, 1, 1] * m[:, 2, 0])
                )
                normal[:, i] = -det if i % 2 else det
            normal[normal[:, 3] > 0] *= -1
            with np.errstate(invalid="ignore", divide="ignore"):
                normal /= np.linalg.norm(normal, axis=1)[:, None]
            zr = self._scale * np.einsum("ij,ij->i", r, r) + self._shift
            eq[a : a + chunk, :4] = normal
            eq[a : a + chunk, 4] = -(np.einsum("ij,ij->i", normal[:, :3], r) + normal[:, 3] * zr)
        return eq

    # -- helpers -------------------------------------------------------------

    def _simplices_i32(self) -> np.ndarray:
        return np.ascontiguousarray(self._simplices, dtype=np.int32)

    def _duplicates(self) -> np.ndarray:
        v = self._vertex_of
        return np.nonzero(v != np.arange(len(v), dtype=v.dtype))[0]

    def _get_locator(self) -> Any:
        if self._locator is None:
            self._locator = _tetflip.Locator(
                self._points, self._simplices_i32(), np.ascontiguousarray(self._neighbors, dtype=np.int32)
            )
        return self._locator

    def _locate(
        self, xi: Any, bruteforce: bool = False, tol: Optional[float] = None, bary: bool = False
    ) -> Tuple[np.ndarray, Optional[np.ndarray], Tuple[int, ...]]:
        q, lead = _as_query(xi)
        t = DEFAULT_TOL if tol is None else float(tol)
        s, b = self._get_locator().find(q, t, bool(bruteforce), bool(bary))
        return s, b, lead

    # -- scipy methods ---------------------------------------------------------

    def find_simplex(self, xi: Any, bruteforce: bool = False, tol: Optional[float] = None) -> np.ndarray:
        """Find the tetrahedron containing each point.

        Parameters
        ----------
        xi : array_like of double, shape (..., 3)
            Points to locate.
        bruteforce : bool, optional
            Scan every tetrahedron instead of walking (slow; for testing).
        tol : float, optional
            Points outside the hull but within `tol` (in barycentric coordinates) of
            a hull tetrahedron are assigned to it. Default ``100 * eps``.

        Returns
        -------
        i : ndarray of int, shape (...)
            Index of a tetrahedron containing each point, -1 outside the hull (and
            for non-finite points). Containment is decided exactly; a point on a
            shared face belongs to either tetrahedron.

        Notes
        -----
        Vectorized in Rust with the GIL released: each query starts from a
        tetrahedron near it (a bucket grid over the vertices) and walks toward it
        by exact orientation tests.
        """
        s, _, lead = self._locate(xi, bruteforce, tol)
        return _as_index(s, self.nsimplex).reshape(lead)

    def lift_points(self, x: Any) -> np.ndarray:
        """Lift points to the paraboloid: ``[x, scale * |x|**2 + shift]``.

        Parameters
        ----------
        x : array_like, shape (..., 3)
            Points.

        Returns
        -------
        z : ndarray, shape (..., 4)
            Lifted points.
        """
        x = np.asarray(x, dtype=np.float64)
        if x.ndim == 0 or x.shape[-1] != 3:
            raise ValueError(f"points must have shape (..., 3), got {x.shape}")
        z = np.empty(x.shape[:-1] + (4,))
        z[..., :3] = x
        z[..., 3] = np.einsum("...i,...i->...", x, x) * self._scale + self._shift
        return z

    def plane_distance(self, xi: Any) -> np.ndarray:
        """Distances of lifted points to the hyperplanes of all tetrahedra.

        Parameters
        ----------
        xi : array_like, shape (..., 3)
            Points.

        Returns
        -------
        d : ndarray, shape (..., nsimplex)
            ``equations[:, :4] @ lift(xi) + equations[:, 4]``: positive when the
            lifted point is below the tetrahedron's hyperplane, i.e. the point is
            inside its circumsphere.
        """
        z = self.lift_points(xi)
        eq = self.equations
        return z @ eq[:, :4].T + eq[:, 4]

    def add_points(self, points: Any, restart: bool = False) -> None:
        """Add points (``incremental=True`` only).

        Parameters
        ----------
        points : array_like, shape (npoints_new, 3)
            New points; they get the indices ``npoints, npoints + 1, ...``.
        restart : bool, optional
            Start over from all points (current and new) instead of inserting the
            new ones into the current triangulation. Both give a Delaunay
            triangulation (the same one unless points are co-spherical). With the
            fast engine (``Delaunay``) insertion is incremental; the paper's
            algorithms (``triangulate(algorithm="trsph*")``) always start over.

        Raises
        ------
        RuntimeError
            If not created with ``incremental=True``, or after :meth:`close`.
        ValueError
            Bad shape or values (the triangulation is then unchanged).
        """
        if not self._incremental or self._closed:
            raise RuntimeError("incremental mode not enabled or already closed")
        new = np.asarray(points, dtype=np.float64)
        if new.ndim != 2 or new.shape[1] != 3:
            raise ValueError(f"points must have shape (n, 3), got {new.shape}")
        allp = np.ascontiguousarray(np.concatenate([self._points, new]))
        if self._inc is not None and not restart:
            try:
                self._inc.insert(np.ascontiguousarray(new))
            except KeyboardInterrupt:
                # The engine went with the interrupted insertion; the triangulation
                # here is unchanged, and the next add_points starts over.
                self._inc = None
                self._engine_lost = True
                raise
            s, n, v, st = self._inc.result()
        else:
            s, n, v, st = _run(
                allp, self._algorithm, self._criterion, self._ties, self._seed, self._workers, self._progress
            )
            if self._inc is not None or self._engine_lost:
                self._inc = _tetflip.Incremental(allp, self._ties, self._seed, self._workers)
                self._engine_lost = False
        self._points = allp
        self._install(s, n, v, st)

    def close(self) -> None:
        """Finish incremental processing: later :meth:`add_points` calls raise ``RuntimeError``."""
        self._closed = True

    def __repr__(self) -> str:
        return f"<{type(self).__name__}: {self.npoints} points, {self.nsimplex} tetrahedra>"


class Triangulation(Delaunay):
    """A triangulation built by :func:`triangulate`: every attribute and method of
    :class:`Delaunay`, plus the paper's counters, the certificate, solid angles,
    improvement by flips, and output to files and mesh libraries.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        The points.
    algorithm : {"fast", "trsph1", "trsph2", "trsph3"}
        Construction (see :func:`triangulate`).
    criterion : {"sphere", "solid-angle"}
        Local optimality criterion.

    Attributes
    ----------
    stats : Stats
        The paper's counters and timings for the construction.
    algorithm, criterion : str
        What was asked for.

    Notes
    -----
    With ``criterion="solid-angle"`` (and after :meth:`improve`) the tetrahedra are
    in general not Delaunay; ``equations`` and ``plane_distance`` still refer to
    them, and :meth:`find_simplex` still works (its walk is randomized).
    """

    def __init__(
        self,
        points: Any,
        algorithm: str = "fast",
        criterion: str = "sphere",
        *,
        ties: str = "auto",
        seed: Optional[int] = None,
        workers: int = -1,
        progress: _progress.Progress = False,
    ) -> None:
        if algorithm not in ALGORITHMS:
            raise ValueError(f"unknown algorithm {algorithm!r}; use one of {ALGORITHMS}")
        if criterion not in CRITERIA:
            raise ValueError(f"unknown criterion {criterion!r}; use one of {CRITERIA}")
        self._algorithm = algorithm
        self._criterion = criterion
        super().__init__(points, ties=ties, seed=seed, workers=workers, progress=progress)

    @property
    def algorithm(self) -> str:
        """The algorithm asked for."""
        return self._algorithm

    @property
    def criterion(self) -> str:
        """The local optimality criterion of the current tetrahedra."""
        return self._criterion

    @property
    def stats(self) -> Stats:
        """The paper's counters for the construction (see :class:`Stats`)."""
        return self._stats

    def verify(self) -> Certificate:
        """Certify the triangulation with exact arithmetic.

        Returns
        -------
        Certificate
            ``valid`` (a triangulation of the convex hull of all points) and
            ``delaunay`` (every interior face locally optimal), with details.
        """
        return certify(self._points, self._simplices)

    def solid_angles(self) -> np.ndarray:
        """Solid angle (steradians) at each vertex of each tetrahedron.

        Returns
        -------
        ndarray of double, shape (nsimplex, 4)
            ``[i, k]`` is the solid angle at vertex ``simplices[i, k]``.
        """
        return _tetflip.solid_angles(self._points, self._simplices_i32())

    def min_solid_angle(self) -> float:
        """The smallest solid angle of any tetrahedron (the paper's MSA), in steradians."""
        return float(self.solid_angles().min())

    def improve(self, criterion: str = "solid-angle") -> "Triangulation":
        """Improve the triangulation by flips until locally optimal under `criterion`.

        From a Delaunay triangulation with ``"solid-angle"`` this is the paper's MSA3a;
        the minimum solid angle never decreases.

        Parameters
        ----------
        criterion : {"solid-angle", "sphere"}
            Criterion to optimize.

        Returns
        -------
        Triangulation
            A new object; this one is unchanged. Its ``stats.algorithm`` is
            ``"improve-solid-angle"`` or ``"improve-sphere"``.
        """
        if criterion not in CRITERIA:
            raise ValueError(f"unknown criterion {criterion!r}; use one of {CRITERIA}")
        s, n, _v, st = _tetflip.improve(self._points, self._simplices_i32(), criterion)
        out = object.__new__(type(self))
        out._incremental = False
        out._closed = True
        out._algorithm = self._algorithm
        out._criterion = criterion
        out._points = self._points
        out._install(s, n, self._vertex_of, st)
        # improve() does not merge duplicates itself; keep the original counts.
        out._stats = Stats(**{**st, "n_vertices": self._stats.n_vertices, "n_duplicates": self._stats.n_duplicates})
        return out

    def write(
        self,
        path: Union[str, "os.PathLike[str]"],
        neigh: bool = False,
        face: bool = False,
        encoding: Optional[str] = None,
        point_data: Optional[Mapping[str, Any]] = None,
        cell_data: Optional[Mapping[str, Any]] = None,
        quality: bool = True,
    ) -> List[str]:
        """Write the mesh in one of the CLI's formats, chosen by the extension.

        Every point is written (duplicates included), and the tetrahedra are
        positively oriented, ``det[b-a, c-a, d-a] > 0``: the convention of VTK,
        Gmsh and Medit, so every format gets them unchanged.

        Parameters
        ----------
        path : str or path-like
            ``NAME.vtu``: VTK XML UnstructuredGrid, VTK_TETRA cells (type 10).
            ``NAME.vtk``: legacy VTK 4.2. ``NAME.msh``: Gmsh MSH 4.1.
            ``NAME.mesh``: Medit (no fields). ``NAME.npz``: numpy archive with
            ``points``, ``tetrahedra``, ``point_data/NAME``, ``cell_data/NAME``.
            ``NAME.node`` or ``NAME.ele``: TetGen ``NAME.node`` (every input point,
            0-based) and ``NAME.ele`` (no fields).
        neigh : bool, optional
            Also write ``NAME.neigh`` (TetGen output only): neighbour ``k`` opposite
            node ``k``, -1 on the hull.
        face : bool, optional
            Also write ``NAME.face`` (TetGen output only): hull triangles,
            counter-clockwise seen from outside.
        encoding : str, optional
            ``"binary"`` (the default where the format has it: ``.vtu`` appended
            raw, ``.vtk`` big-endian, ``.msh``, ``.npz``), ``"zlib"`` (``.vtu``
            appended, compressed), ``"base64"`` (``.vtu`` inline) or ``"ascii"``.
        point_data, cell_data : mapping of str to array_like, optional
            Named per-point arrays (shape ``(npoints,)`` or ``(npoints, k)``) and
            per-tetrahedron arrays (``(nsimplex,)`` or ``(nsimplex, k)``).
        quality : bool, optional
            Add the cell data ``volume``, ``min_solid_angle`` (steradians) and
            ``radius_ratio`` (3 inradius / circumradius; 1 for the regular
            tetrahedron). Default True.

        Returns
        -------
        list of str
            The files written.

        Raises
        ------
        ValueError
            Unknown extension or encoding, `neigh`/`face` with a non-TetGen
            format, or a field of the wrong shape.
        """
        from ._io import write_mesh

        return write_mesh(
            self,
            path,
            neigh=neigh,
            face=face,
            encoding=encoding,
            point_data=point_data,
            cell_data=cell_data,
            quality=quality,
        )

    def to_meshio(self) -> Any:
        """The mesh as a ``meshio.Mesh`` with one ``"tetra"`` cell block.

        Raises
        ------
        ImportError
            If meshio is not installed (``pip install meshio``).
        """
        try:
            import meshio
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_meshio() needs meshio: pip install meshio") from e
        return meshio.Mesh(self._points, [("tetra", np.asarray(self._simplices))])

    def to_pyvista(self) -> Any:
        """The mesh as a ``pyvista.UnstructuredGrid`` of VTK_TETRA cells.

        Raises
        ------
        ImportError
            If pyvista is not installed (``pip install pyvista``).
        """
        try:
            import pyvista
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pyvista() needs pyvista: pip install pyvista") from e
        return pyvista.UnstructuredGrid({pyvista.CellType.TETRA: np.asarray(self._simplices)}, self._points)


def triangulate(
    points: Any,
    algorithm: str = "fast",
    criterion: str = "sphere",
    *,
    ties: str = "auto",
    seed: Optional[int] = None,
    workers: int = -1,
    progress: _progress.Progress = False,
) -> Triangulation:
    """Triangulate a 3-D point set with one of the paper's algorithms.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        The points. Duplicates are merged into their first occurrence.
    algorithm : {"fast", "trsph1", "trsph2", "trsph3", "fast-flips"}, optional
        ``"fast"`` (the default): BRIO/Hilbert order, walking point location and
        Bowyer-Watson insertion, exact. ``"trsph1"``: sorted insertion outside the
        hull with flips after each point; ``"trsph2"``/``"trsph3"``: initial
        triangulation first, then all its interior faces flipped (newest/oldest
        first). ``"fast-flips"``: the fast engine's order with insertion by flips.
        TRSPH1 always ends Delaunay (Joe's theorem); TRSPH2 and TRSPH3 end
        pseudo-locally optimal, which is Delaunay unless NLONT
        configurations remain -- :meth:`Triangulation.verify` tells.
    criterion : {"sphere", "solid-angle"}, optional
        ``"sphere"`` gives the Delaunay triangulation (TRSPH*i*); ``"solid-angle"``
        the max-min solid angle variant (TRMMSA*i*).
    ties : {"auto", "strict", "pull"}, optional
        Which Delaunay triangulation of co-spherical points the fast engines build:
        ``"pull"`` the one with the fewest tetrahedra (symbolic perturbation),
        ``"strict"`` the fastest on structured input; ``"auto"`` is strict on
        structured input (grids, planes, quantized coordinates) and pulls
        otherwise (points all on one sphere or free of exact ties).
        The paper's algorithms take ``"auto"`` only.
    seed : int, optional
        Seed of the fast engines' random insertion order and walk; the output is a function of
        the points and these options.
    workers : int, optional
        Threads of the fast engine (scipy's name): -1, the default, one per core.
        Every count of 2 or more gives the same triangulation, simplex for
        simplex; 1 runs the sequential engine, whose simplices are the same set
        wherever the Delaunay triangulation is unique (general position, or
        ``ties="pull"``).
    progress : bool or callable, optional
        ``True`` shows a progress bar on stderr (tqdm's if it is installed, else
        one in its style) while the fast engine inserts the points; a callable is
        called as ``progress(done, total)`` about ten times a second instead (an
        exception it raises stops the construction). Default ``False``.

    Returns
    -------
    Triangulation
        With every :class:`Delaunay` attribute plus ``stats``, ``verify()``,
        ``solid_angles()``, ``min_solid_angle()``, ``improve()``, ``write()``,
        ``to_meshio()`` and ``to_pyvista()``.

    Raises
    ------
    ValueError
        Bad shape, unknown algorithm or criterion.
    TriangulationError
        (a ``ValueError``) non-finite, too few distinct, collinear or co-planar points.

    Examples
    --------
    >>> import numpy as np, tetflip
    >>> g = np.stack(np.meshgrid(*[np.arange(3.0)] * 3), -1).reshape(-1, 3)
    >>> t = tetflip.triangulate(g, algorithm="trsph2")
    >>> t.verify().delaunay
    True
    """
    return Triangulation(
        points, algorithm=algorithm, criterion=criterion, ties=ties, seed=seed, workers=workers, progress=progress
    )
