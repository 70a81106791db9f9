"""Type stubs of the native module ``tetflip._tetflip`` (internal; use the ``tetflip`` package)."""

from typing import Any, Callable, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

MAX_POINTS: int
"""The most points a triangulation can have (int32 vertex indices)."""

class TriangulationError(ValueError):
    """The points cannot be triangulated (non-finite, too few distinct, collinear, co-planar, or too many)."""

_Stats = Dict[str, Union[str, int, float]]
_Tri = Tuple[npt.NDArray[np.int32], npt.NDArray[np.int32], npt.NDArray[np.int32], _Stats]

def triangulate(
    points: npt.NDArray[np.float64],
    algorithm: str,
    criterion: str,
    ties: str = "auto",
    seed: Optional[int] = None,
    workers: int = -1,
    progress: Optional[Callable[[int], Any]] = None,
) -> _Tri:
    """(simplices, neighbors, vertex_of, stats) of an (n, 3) float64 array; GIL released.
    `progress(done)` is called about ten times a second with the points inserted."""

def improve(points: npt.NDArray[np.float64], simplices: npt.NDArray[np.int32], criterion: str) -> _Tri:
    """Flip positively oriented `simplices` until locally optimal under `criterion`."""

def certify(
    points: npt.NDArray[np.float64], simplices: npt.NDArray[np.int32]
) -> Dict[str, Union[bool, int, List[str], List[Tuple[int, int, int, int, int, bool]]]]:
    """The exact certificate as a dict (see ``tetflip.Certificate``)."""

def solid_angles(points: npt.NDArray[np.float64], simplices: npt.NDArray[np.int32]) -> npt.NDArray[np.float64]:
    """(m, 4) solid angles at the vertices."""

def transform(points: npt.NDArray[np.float64], simplices: npt.NDArray[np.int32]) -> npt.NDArray[np.float64]:
    """(m, 4, 3) barycentric transforms in scipy's layout; NaN rows where no transform accurate to 1e-10 exists."""

def vertex_neighbor_vertices(
    n: int, simplices: npt.NDArray[np.int32]
) -> Tuple[npt.NDArray[np.int32], npt.NDArray[np.int32]]:
    """(indptr, indices) of the vertex adjacency, rows sorted."""

def orientations(points: npt.NDArray[np.float64], simplices: npt.NDArray[np.int32]) -> npt.NDArray[np.int8]:
    """Exact sign (+1, 0, -1) of det[b-a, c-a, d-a] for each tetrahedron."""

def write_mesh(
    path: str,
    points: npt.NDArray[np.float64],
    simplices: npt.NDArray[np.int32],
    neighbors: npt.NDArray[np.int32],
    neigh: bool = False,
    face: bool = False,
    encoding: Optional[str] = None,
    point_data: List[Tuple[str, npt.NDArray[np.float64]]] = ...,
    cell_data: List[Tuple[str, npt.NDArray[np.float64]]] = ...,
    quality: bool = True,
) -> List[str]:
    """Write a mesh with the CLI's writers (format by extension); the paths written."""

def _raise_panic(on_worker: bool) -> None:
    """Test hook: a Rust panic inside the extension, which must arrive as RuntimeError."""

class Locator:
    """Point location: bucket-grid start, exact visibility walk, brute-force fallback."""

    def __init__(
        self,
        points: npt.NDArray[np.float64],
        simplices: npt.NDArray[np.int32],
        neighbors: npt.NDArray[np.int32],
    ) -> None: ...
    def find(
        self, xi: npt.NDArray[np.float64], tol: float, bruteforce: bool = False, want_bary: bool = False
    ) -> Tuple[npt.NDArray[np.int32], Optional[npt.NDArray[np.float64]]]:
        """(simplex per query, -1 outside; barycentric coordinates (k, 4) if asked)."""

class Incremental:
    """The fast engine kept between insertions (used by ``Delaunay(incremental=True)``)."""

    def __init__(self, points: npt.NDArray[np.float64], ties: str = "auto", seed: Optional[int] = None) -> None: ...
    def insert(self, points: npt.NDArray[np.float64]) -> None:
        """Insert more points (the next indices); on error nothing changes."""
    def result(self) -> _Tri:
        """(simplices, neighbors, vertex_of, stats) of the current triangulation."""

def read_points(
    path: str, format: Optional[str] = None, columns: Optional[str] = None, skip_non_finite: bool = False
) -> Tuple[npt.NDArray[np.float64], List[Tuple[str, npt.NDArray[np.float64]]], List[str]]:
    """(points, [(name, (n, k) array)], notes) of a point file read with the CLI's readers."""

def voronoi(
    points: npt.NDArray[np.float64], ties: str = "auto", seed: Optional[int] = None, workers: int = -1
) -> Dict[str, npt.NDArray[Any]]:
    """The exact Voronoi diagram as arrays (tetflip_core::voronoi)."""

def voronoi_cells(
    points: npt.NDArray[np.float64],
    lo: List[float],
    hi: List[float],
    workers: int = -1,
    periodic: List[bool] = ...,
    tilt: Optional[List[float]] = None,
    polyhedra: bool = True,
) -> Dict[str, npt.NDArray[Any]]:
    """The exact Voronoi cells in a box as arrays (tetflip_core::voronoi::cells),
    or without polyhedra their measures alone (tetflip_core::voronoi::measures)."""

# A tile of tetflip.distributed (tetflip_core::tiles).

def tile_queries(
    points: npt.NDArray[np.float64],
    simplices: npt.NDArray[np.int32],
    neighbors: npt.NDArray[np.int32],
    local: npt.NDArray[np.bool_],
    boxes: npt.NDArray[np.float64],
    me: int,
    full: bool,
    fresh: Optional[npt.NDArray[np.bool_]] = None,
) -> Tuple[
    npt.NDArray[np.int32], npt.NDArray[np.int32], npt.NDArray[np.uint8], npt.NDArray[np.float64], npt.NDArray[np.int32]
]:
    """(target tile, asking tetrahedron, face (4: circumsphere), points (k, 12), vertices to revisit)."""

def tile_owned(simplices: npt.NDArray[np.int32], gidx: npt.NDArray[np.int64], nlocal: int) -> npt.NDArray[np.int64]:
    """The tetrahedra (global indices) whose smallest global vertex is one of the first nlocal."""

class TileIndex:
    """A tile's points with their k-d tree, kept between rounds."""

    def __init__(self, points: npt.NDArray[np.float64]) -> None: ...
    def __len__(self) -> int: ...
    def answer(
        self,
        face: npt.NDArray[np.uint8],
        geometry: npt.NDArray[np.float64],
        offsets: npt.NDArray[np.int64],
        margin: float = 0.0,
    ) -> List[Tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]]:
        """Per asker (rows offsets[k]..offsets[k+1]): (indices answering, indices near)."""
