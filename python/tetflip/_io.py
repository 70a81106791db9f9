"""Writing meshes in the CLI's formats (TetGen .node/.ele/.neigh/.face, VTK .vtu and
legacy .vtk, Gmsh .msh 4.1, Medit .mesh, numpy .npz) through the CLI's own writers
(the Rust crate tetflip-io), all or nothing."""

from __future__ import annotations

import os
from typing import Any, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _tetflip


def _fields(data: Optional[Mapping[str, Any]], count: int, what: str) -> List[Tuple[str, npt.NDArray[np.float64]]]:
    out = []
    for name, values in (data or {}).items():
        a = np.asarray(values, dtype=np.float64)
        if a.ndim == 1:
            a = a.reshape(-1, 1)
        if a.ndim != 2 or a.shape[0] != count:
            raise ValueError(f"{what} {name!r} must have shape ({count},) or ({count}, k), got {np.shape(values)}")
        out.append((str(name), np.ascontiguousarray(a)))
    return out


def write_mesh(
    tri: Any,
    path: Union[str, "os.PathLike[str]"],
    neigh: bool = False,
    face: bool = False,
    encoding: Optional[str] = None,
    point_data: Optional[Mapping[str, Any]] = None,
    cell_data: Optional[Mapping[str, Any]] = None,
    quality: bool = True,
) -> List[str]:
    """Write `tri` to `path` (see :meth:`tetflip.Triangulation.write`)."""
    points = np.ascontiguousarray(tri.points, dtype=np.float64)
    simplices = np.ascontiguousarray(tri.simplices, dtype=np.int32)
    return _tetflip.write_mesh(
        os.fspath(path),
        points,
        simplices,
        np.ascontiguousarray(tri.neighbors, dtype=np.int32),
        bool(neigh),
        bool(face),
        encoding,
        _fields(point_data, len(points), "point_data"),
        _fields(cell_data, len(simplices), "cell_data"),
        bool(quality),
    )
