"""tetflip: 3-D Delaunay triangulation by face flips (B. Joe, 1989), with exact predicates.

A drop-in for :class:`scipy.spatial.Delaunay` and :class:`scipy.spatial.Voronoi`
in three dimensions (:class:`Delaunay`, :class:`Voronoi`, with exact
combinatorics), the paper's algorithms with their counters and an exact
certificate (:func:`triangulate`, :func:`certify`), and 3-D linear interpolation
(:mod:`tetflip.interpolate`).

Orientation convention: every tetrahedron ``(a, b, c, d)`` in ``simplices`` is
positively oriented, ``det[b - a, c - a, d - a] > 0`` (VTK's convention).
"""

from . import interpolate
from ._delaunay import (
    Certificate,
    Delaunay,
    NlontConfiguration,
    Stats,
    Triangulation,
    TriangulationError,
    certify,
    triangulate,
)
from ._io import read_points
from ._tetflip import __version__
from ._voronoi import Voronoi, VoronoiCells, voronoi_cells

__all__ = [
    "Delaunay",
    "Voronoi",
    "VoronoiCells",
    "voronoi_cells",
    "Triangulation",
    "Stats",
    "Certificate",
    "NlontConfiguration",
    "TriangulationError",
    "triangulate",
    "certify",
    "read_points",
    "interpolate",
    "__version__",
]
