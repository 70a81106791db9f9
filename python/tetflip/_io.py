"""Writing meshes in the CLI's formats (TetGen .node/.ele/.neigh/.face, VTK .vtu)
through the CLI's own writers (the Rust crate tetflip-io), all or nothing."""

from __future__ import annotations

import os
from typing import Any, List, Union

import numpy as np

from . import _tetflip


def write_mesh(tri: Any, path: Union[str, "os.PathLike[str]"], neigh: bool = False, face: bool = False) -> List[str]:
    """Write `tri` to `path` (see :meth:`tetflip.Triangulation.write`)."""
    return _tetflip.write_mesh(
        os.fspath(path),
        np.ascontiguousarray(tri.points, dtype=np.float64),
        np.ascontiguousarray(tri.simplices, dtype=np.int32),
        np.ascontiguousarray(tri.neighbors, dtype=np.int32),
        bool(neigh),
        bool(face),
    )
