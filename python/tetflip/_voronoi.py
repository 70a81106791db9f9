"""tetflip.Voronoi: scipy.spatial.Voronoi for 3-D, with exact combinatorics."""

from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _tetflip
from ._delaunay import TIES, _as_points, _check_workers, _index_dtype


def _lists(offsets: np.ndarray, values: np.ndarray) -> List[List[int]]:
    """CSR rows as Python lists (scipy's ``ridge_vertices`` and ``regions``)."""
    flat = values.tolist()
    bounds = offsets.tolist()
    return [flat[a:b] for a, b in zip(bounds[:-1], bounds[1:])]


class Voronoi:
    """Voronoi diagram of a 3-D point set: a drop-in for
    :class:`scipy.spatial.Voronoi` in three dimensions.

    Built from tetflip's exact Delaunay triangulation. Co-spherical Delaunay
    tetrahedra share one Voronoi vertex (decided by the exact in-sphere test), so a
    grid gives cubes, not clusters of nearly equal vertices joined by zero-length
    edges; a ridge is listed only when it is a true two-dimensional face (decided
    exactly); there is no spurious empty region.

    Parameters
    ----------
    points : array_like, shape (npoints, 3)
        Coordinates of the points.
    furthest_site : bool, optional
        Not supported (must be ``False``); accepted for signature compatibility.
    incremental : bool, optional
        Allow :meth:`add_points` (which recomputes the diagram of all the points).
    qhull_options : str, optional
        Accepted for compatibility with scipy and ignored (there is no qhull).
    workers : int, optional (keyword only)
        Threads for the triangulation: -1 (the default) one per core, or a count.

    Attributes
    ----------
    points : ndarray of double, shape (npoints, 3)
        The input points.
    vertices : ndarray of double, shape (nvertices, 3)
        The Voronoi vertices (circumcentres of the Delaunay tetrahedra, one per
        group of co-spherical ones).
    ridge_points : ndarray of ints, shape (nridges, 2)
        The two points each Voronoi ridge (face) lies between, ``p < q``.
    ridge_vertices : list of list of ints
        The vertices of each ridge in cyclic order round the face; ``-1`` (last)
        for an unbounded ridge.
    regions : list of list of ints
        The vertices of each Voronoi cell (increasing; ``-1`` last when the cell is
        unbounded, i.e. its point is on the convex hull).
    point_region : ndarray of ints, shape (npoints,)
        The region of each input point. A duplicate point shares the region of the
        point it repeats (scipy gives it ``-1``, which indexes the last region).
    ridge_dict : dict
        ``{(p, q): ridge_vertices}`` for every ridge, as in scipy.
    volumes : ndarray of double, shape (npoints,)
        The volume of each point's cell (``inf`` when unbounded). Not in scipy.
    ridge_areas : ndarray of double, shape (nridges,)
        The area of each ridge (``inf`` when unbounded). Not in scipy.
    ridge_vertices_csr, regions_csr : tuple of two ndarrays (indptr, indices)
        ``ridge_vertices`` and ``regions`` as NumPy arrays, without Python lists:
        ridge ``r``'s vertices are ``indices[indptr[r]:indptr[r + 1]]``.
    furthest_site : bool
        Always ``False``.
    ndim, npoints : int
        3, and the number of input points.
    min_bound, max_bound : ndarray of double, shape (3,)
        Bounding box of the points.

    Raises
    ------
    ValueError
        Wrong shape (not ``(n, 3)``), empty or non-numeric input.
    TriangulationError
        (a subclass of ``ValueError``) non-finite coordinates, fewer than 4 distinct
        points, all points co-planar, or too many points.

    Examples
    --------
    >>> import numpy as np
    >>> from tetflip import Voronoi
    >>> g = np.arange(3.0)
    >>> pts = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    >>> vor = Voronoi(pts)
    >>> len(vor.vertices)  # one per grid cube: 8 co-spherical corners each
    8
    >>> centre = vor.regions[vor.point_region[13]]
    >>> sorted(vor.vertices[centre].tolist())[0]
    [0.5, 0.5, 0.5]
    >>> float(vor.volumes[13])
    1.0
    """

    furthest_site = False
    ndim = 3

    def __init__(
        self,
        points: Any,
        furthest_site: bool = False,
        incremental: bool = False,
        qhull_options: Optional[str] = None,
        *,
        workers: int = -1,
        ties: str = "auto",
    ) -> None:
        if furthest_site:
            raise NotImplementedError("furthest-site Voronoi diagrams are not supported by tetflip")
        if ties not in TIES:
            raise ValueError(f"unknown ties {ties!r}; use one of {TIES}")
        self._workers = _check_workers(workers)
        self._ties = ties
        self._incremental = bool(incremental)
        self._closed = False
        self._build(_as_points(points))

    def _build(self, pts: np.ndarray) -> None:
        d: Dict[str, np.ndarray] = _tetflip.voronoi(pts, self._ties, None, self._workers)
        self._points = pts
        idx = _index_dtype(max(len(pts), len(d["vertices"])))
        self.vertices: np.ndarray = d["vertices"]
        self.ridge_points: np.ndarray = d["ridge_points"].astype(idx, copy=False)
        self.point_region: np.ndarray = d["point_region"].astype(np.intp)
        self._ridge_csr = (d["ridge_offsets"], d["ridge_vertices"].astype(idx, copy=False))
        self._region_csr = (d["region_offsets"], d["region_vertices"].astype(idx, copy=False))
        self._region_point = d["region_point"]
        self.ridge_areas: np.ndarray = d["ridge_areas"]
        self.volumes: np.ndarray = d["volumes"][self.point_region]
        self._ridge_lists: Optional[List[List[int]]] = None
        self._region_lists: Optional[List[List[int]]] = None

    @property
    def points(self) -> np.ndarray:
        """The input points, shape (npoints, 3)."""
        return self._points

    @property
    def npoints(self) -> int:
        """The number of input points."""
        return len(self._points)

    @property
    def min_bound(self) -> np.ndarray:
        """The smallest coordinates of the points, shape (3,)."""
        return self._points.min(axis=0)

    @property
    def max_bound(self) -> np.ndarray:
        """The largest coordinates of the points, shape (3,)."""
        return self._points.max(axis=0)

    @property
    def ridge_vertices_csr(self) -> Tuple[np.ndarray, np.ndarray]:
        """``(indptr, indices)``: ridge ``r``'s vertices are ``indices[indptr[r]:indptr[r + 1]]``."""
        return self._ridge_csr

    @property
    def regions_csr(self) -> Tuple[np.ndarray, np.ndarray]:
        """``(indptr, indices)``: region ``k``'s vertices are ``indices[indptr[k]:indptr[k + 1]]``."""
        return self._region_csr

    @property
    def ridge_vertices(self) -> List[List[int]]:
        """The vertices of each ridge in cyclic order, ``-1`` last when unbounded (lists, built on first use)."""
        if self._ridge_lists is None:
            self._ridge_lists = _lists(*self._ridge_csr)
        return self._ridge_lists

    @property
    def regions(self) -> List[List[int]]:
        """The vertices of each region, ``-1`` last when unbounded (lists, built on first use)."""
        if self._region_lists is None:
            self._region_lists = _lists(*self._region_csr)
        return self._region_lists

    @property
    def ridge_dict(self) -> Dict[Tuple[int, int], List[int]]:
        """``{(p, q): ridge_vertices}`` for every ridge."""
        return {(int(p), int(q)): rv for (p, q), rv in zip(self.ridge_points.tolist(), self.ridge_vertices)}

    def add_points(self, points: Any, restart: bool = False) -> None:
        """Add points (``incremental=True`` only); the diagram of all the points is
        recomputed. ``restart`` is accepted for scipy's signature."""
        if not self._incremental:
            raise RuntimeError("Voronoi was not created with incremental=True")
        if self._closed:
            raise RuntimeError("add_points after close()")
        new = _as_points(points, "new points")
        self._build(np.concatenate([self._points, new]))

    def close(self) -> None:
        """Finish incremental processing (further :meth:`add_points` raise)."""
        self._closed = True

    def __repr__(self) -> str:
        counts = f"{self.npoints} points, {len(self.vertices)} vertices, {len(self.ridge_points)} ridges"
        return f"<tetflip.Voronoi: {counts}>"


def _box(box: Any) -> Tuple[List[float], List[float]]:
    """``(lo, hi)`` from ``(lo, hi)``, a (2, 3) array or six numbers ``x0 y0 z0 x1 y1 z1``."""
    try:
        b = np.asarray(box, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"box must be (lo, hi) or six numbers x0 y0 z0 x1 y1 z1: {e}") from None
    if b.shape not in ((2, 3), (6,)):
        raise ValueError(f"box must be (lo, hi) or six numbers x0 y0 z0 x1 y1 z1, got shape {b.shape}")
    b = b.reshape(2, 3)
    return b[0].tolist(), b[1].tolist()


class VoronoiCells:
    """The Voronoi cells of a point set clipped to a box (:func:`voronoi_cells`),
    as NumPy arrays in CSR form.

    Attributes
    ----------
    points : ndarray of double, shape (npoints, 3)
        The input points.
    box : ndarray of double, shape (2, 3)
        The box's low and high corners.
    periodic : list of 3 bools
        The periodic axes.
    tilt : list of 3 floats or None
        A triclinic box's tilts ``(xy, xz, yz)`` (:func:`voronoi_cells`), else None.
    lattice : ndarray of double, shape (3, 3)
        The periods as rows (the lattice vectors ``a``, ``b``, ``c``; a zero row
        along an axis that is not periodic): the image of point ``j`` across a
        face is ``points[j] + face_shift @ lattice``.
    volumes : ndarray of double, shape (npoints,)
        The volume of each point's cell (0 for a duplicate point; the point it
        repeats has the cell). They sum to the box's volume.
    cell_faces : ndarray of int64, shape (npoints + 1,)
        Cell ``i``'s faces are ``cell_faces[i]:cell_faces[i + 1]``.
    face_neighbors : ndarray of int64, shape (nfaces,)
        The point on the other side of each face, or a wall as voro++ numbers
        them: -1 and -2 the low and high x walls, -3 and -4 for y, -5 and -6 for z.
    face_areas : ndarray of double, shape (nfaces,)
        Each face's area.
    face_shifts : ndarray of int8, shape (nfaces, 3)
        Which periodic image of the neighbour is across each face: the lattice
        vectors added (the neighbour's point plus ``face_shifts @ lattice``, in an
        orthorhombic box ``face_shifts * (hi - lo)``; all zero in a box and on walls).
    polyhedra : bool
        Whether the cells' vertices and faces were computed (``polyhedra=`` of
        :func:`voronoi_cells`); without them the four attributes below are None
        and each cell's faces are listed by increasing neighbour.
    face_offsets : ndarray of int64, shape (nfaces + 1,), or None
        Face ``f``'s vertices are ``face_vertices[face_offsets[f]:face_offsets[f + 1]]``,
        counter-clockwise seen from outside the cell.
    face_vertices : ndarray of int32, or None
        Indices into the face's cell's vertices.
    cell_vertices : ndarray of int64, shape (npoints + 1,), or None
        Cell ``i``'s vertices are ``vertices[cell_vertices[i]:cell_vertices[i + 1]]``.
    vertices : ndarray of double, shape (nvertices, 3), or None
        Every cell's vertices (a vertex shared by several cells appears in each).

    Examples
    --------
    >>> import numpy as np
    >>> from tetflip import voronoi_cells
    >>> g = np.arange(3.0)
    >>> pts = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    >>> cells = voronoi_cells(pts, box=[-0.5, -0.5, -0.5, 2.5, 2.5, 2.5])
    >>> float(cells.volumes.sum()), float(cells.volumes[13])
    (27.0, 1.0)
    >>> sorted(cells.neighbors(0).tolist())
    [-5, -3, -1, 1, 3, 9]
    """

    def __init__(
        self,
        points: np.ndarray,
        box: np.ndarray,
        arrays: Dict[str, np.ndarray],
        periodic: Optional[List[bool]] = None,
        tilt: Optional[List[float]] = None,
    ) -> None:
        self.points = points
        self.box = box
        self.periodic = periodic if periodic is not None else [False, False, False]
        self.tilt = tilt
        size = box[1] - box[0]
        lattice = np.diag(np.where(self.periodic, size, 0.0))
        if tilt is not None:
            lattice[1, 0], lattice[2, 0], lattice[2, 1] = tilt
        self.lattice: np.ndarray = lattice
        self.volumes: np.ndarray = arrays["volumes"]
        self.cell_faces: np.ndarray = arrays["cell_faces"]
        self.face_neighbors: np.ndarray = arrays["face_neighbors"]
        self.face_areas: np.ndarray = arrays["face_areas"]
        self.face_shifts: np.ndarray = arrays["face_shifts"]
        self.polyhedra: bool = "vertices" in arrays
        self.face_offsets: Optional[np.ndarray] = arrays.get("face_offsets")
        self.face_vertices: Optional[np.ndarray] = arrays.get("face_vertices")
        self.cell_vertices: Optional[np.ndarray] = arrays.get("cell_vertices")
        self.vertices: Optional[np.ndarray] = arrays.get("vertices")

    def __len__(self) -> int:
        return len(self.volumes)

    def neighbors(self, i: int) -> np.ndarray:
        """The neighbour (point index, or negative wall id) across each face of cell ``i``."""
        return self.face_neighbors[self.cell_faces[i] : self.cell_faces[i + 1]]

    def shifts(self, i: int) -> np.ndarray:
        """The image of the neighbour across each face of cell ``i`` (periods per axis)."""
        return self.face_shifts[self.cell_faces[i] : self.cell_faces[i + 1]]

    def areas(self, i: int) -> np.ndarray:
        """The area of each face of cell ``i`` (in the order of :meth:`neighbors`)."""
        return self.face_areas[self.cell_faces[i] : self.cell_faces[i + 1]]

    def _polyhedra(self, what: str) -> None:
        if not self.polyhedra:
            raise ValueError(f"{what} needs the cells' polyhedra: call voronoi_cells(..., polyhedra=True)")

    def cell_points(self, i: int) -> np.ndarray:
        """The vertices of cell ``i``, shape (k, 3)."""
        self._polyhedra("cell_points")
        assert self.vertices is not None and self.cell_vertices is not None
        return self.vertices[self.cell_vertices[i] : self.cell_vertices[i + 1]]

    def faces(self, i: int) -> List[np.ndarray]:
        """The faces of cell ``i``, each an array of indices into :meth:`cell_points`."""
        self._polyhedra("faces")
        assert self.face_offsets is not None and self.face_vertices is not None
        f0, f1 = self.cell_faces[i], self.cell_faces[i + 1]
        off = self.face_offsets
        return [self.face_vertices[off[f] : off[f + 1]] for f in range(f0, f1)]

    def to_pyvista(self) -> Any:
        """The cells as a ``pyvista.UnstructuredGrid`` of polyhedra (one per point
        with a cell), with ``volume`` and ``point_id`` cell data. Needs pyvista, and
        the polyhedra (``polyhedra=True``)."""
        self._polyhedra("to_pyvista")
        assert self.face_offsets is not None and self.face_vertices is not None
        assert self.cell_vertices is not None and self.vertices is not None
        try:
            import pyvista as pv
        except ImportError as e:
            raise ImportError("to_pyvista needs pyvista: pip install pyvista") from e
        cells: List[int] = []
        ids: List[int] = []
        for i in range(len(self)):
            f0, f1 = int(self.cell_faces[i]), int(self.cell_faces[i + 1])
            if f0 == f1:
                continue
            base = int(self.cell_vertices[i])
            stream = [f1 - f0]
            for f in range(f0, f1):
                face = self.face_vertices[self.face_offsets[f] : self.face_offsets[f + 1]]
                stream.append(len(face))
                stream.extend((face + base).tolist())
            cells.append(len(stream))
            cells.extend(stream)
            ids.append(i)
        grid = pv.UnstructuredGrid(
            np.asarray(cells, dtype=np.int64), np.full(len(ids), 42, dtype=np.uint8), self.vertices
        )
        grid.cell_data["volume"] = self.volumes[ids]
        grid.cell_data["point_id"] = np.asarray(ids, dtype=np.int64)
        return grid

    def __repr__(self) -> str:
        return f"<tetflip.VoronoiCells: {len(self)} cells, {len(self.face_neighbors)} faces>"


def voronoi_cells(
    points: Any,
    box: Any,
    periodic: Any = False,
    *,
    tilt: Any = None,
    workers: int = -1,
    polyhedra: bool = True,
) -> VoronoiCells:
    """The Voronoi cells of ``points`` clipped to an axis-aligned box, with exact
    combinatorics: which faces, vertices and neighbours each cell has is decided
    by exact signs (the cells are cut by their Voronoi neighbours' bisectors and
    the walls, each vertex kept as the three planes it lies on); volumes, areas
    and coordinates are floating point.

    Parameters
    ----------
    points : array_like, shape (npoints, 3)
        The points, all inside the closed box.
    box : array_like
        ``(lo, hi)``, a (2, 3) array, or six numbers ``x0 y0 z0 x1 y1 z1``.
    periodic : bool, str or sequence of 3 bools, optional
        Periodic along all axes (``True``), those named (``"xyz"``, ``"xz"``...), or
        those set (``[True, False, True]``). The box is then one period, and along a
        periodic axis every point must be in ``[lo, hi)``. A face's neighbour may then
        be an image of a point (or of the cell's own point); ``neighbors`` names the
        point.
    tilt : sequence of 3 floats, optional (keyword only)
        A triclinic box, as LAMMPS writes one: tilts ``(xy, xz, yz)``, with
        ``periodic=True``. The periods are then ``a = (x1 - x0, 0, 0)``,
        ``b = (xy, y1 - y0, 0)`` and ``c = (xz, yz, z1 - z0)`` from the low corner,
        and every point must be in the box: ``lo + f0 a + f1 b + f2 c`` with each
        ``f`` in ``[0, 1)`` (decided exactly; wrap the points first), and each
        tilt at most the side it tilts along (``|xy|, |xz| <= x1 - x0``,
        ``|yz| <= y1 - y0``; LAMMPS keeps them within half). freud's box
        ``Box(Lx, Ly, Lz, xy, xz, yz)`` has the tilts ``(xy Ly, xz Lz, yz Lz)``, its
        low corner at ``-(a + b + c) / 2``.
    workers : int, optional (keyword only)
        Threads: -1 (the default) one per core, or a count.
    polyhedra : bool, optional (keyword only)
        With False, only the measures: ``volumes``, and per face its neighbour,
        shift and area (each cell's faces by increasing neighbour); no vertices
        or face cycles. The same faces and, to rounding, the same numbers,
        computed straight from the triangulation without the diagram (in a
        periodic box, the cells that images can reach searched as with
        polyhedra): in a box at 10^6 uniform points 0.63x the time and 0.4x the
        peak memory.

    Returns
    -------
    VoronoiCells

    Raises
    ------
    TriangulationError
        Fewer than 4 distinct points, all co-planar, non-finite coordinates, an
        empty box, or a point outside the box (named by its index).
    """
    axes = _periodic_axes(periodic)
    workers = _check_workers(workers)
    pts = _as_points(points)
    lo, hi = _box(box)
    tilts = None
    if tilt is not None:
        t = np.asarray(tilt, dtype=np.float64)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise ValueError(f"tilt must be three finite numbers (xy, xz, yz), got {tilt!r}")
        if axes != [True, True, True]:
            raise ValueError("tilt needs periodic=True: a triclinic box is periodic along all three lattice vectors")
        tilts = t.tolist()
    arrays = _tetflip.voronoi_cells(pts, lo, hi, int(workers), axes, tilts, bool(polyhedra))
    return VoronoiCells(pts, np.array([lo, hi]), arrays, axes, tilts)


def _periodic_axes(periodic: Any) -> List[bool]:
    """Three flags from ``periodic`` (bool, axis letters, or three bools)."""
    if isinstance(periodic, (bool, np.bool_)):
        return [bool(periodic)] * 3
    if isinstance(periodic, str):
        bad = set(periodic.lower()) - set("xyz")
        if bad or not periodic:
            raise ValueError(f"periodic={periodic!r}: name axes with the letters x, y and z (as 'xyz' or 'xz')")
        return [c in periodic.lower() for c in "xyz"]
    flags = list(periodic)
    if len(flags) != 3:
        raise ValueError(f"periodic must be a bool, axis letters or three bools, got {periodic!r}")
    return [bool(f) for f in flags]
