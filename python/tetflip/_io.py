"""Writing meshes in the CLI's formats (TetGen .node/.ele/.neigh/.face, VTK .vtu and
legacy .vtk, Gmsh .msh 4.1, Medit .mesh, numpy .npz) through the CLI's own writers
(the Rust crate tetflip-io), all or nothing."""

from __future__ import annotations

import os
import warnings
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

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


def read_points(
    path: Union[str, "os.PathLike[str]"],
    format: Optional[str] = None,
    *,
    columns: Optional[str] = None,
    skip_non_finite: bool = False,
) -> Tuple[npt.NDArray[np.float64], Dict[str, npt.NDArray[np.float64]]]:
    """Read a point file with the CLI's readers.

    Parameters
    ----------
    path : str or path-like
        Text (``x y z`` and extra columns, with an optional header line; ``.xyz``,
        ``.txt``, ``.csv``, ...), TetGen ``.node``, PLY (ASCII or binary), PCL
        ``.pcd`` (ascii, binary, binary_compressed), OFF, OBJ, LAS/LAZ or NumPy
        ``.npy``.
    format : str, optional
        The format (``"xyz"``, ``"node"``, ``"ply"``, ``"pcd"``, ``"off"``,
        ``"obj"``, ``"las"``, ``"npy"``) instead of the one the extension (or else
        the content) says.
    columns : str, optional
        Where x, y and z are: three 1-based column numbers (``"4,5,6"``) or names
        (``"X,Y,Z"``) of text columns, PLY properties or PCD fields.
    skip_non_finite : bool, optional
        Drop points with a NaN or infinite coordinate (PCL's marker of a missing
        return) instead of raising; a warning says how many.

    Returns
    -------
    points : ndarray of float64, shape (n, 3)
    data : dict of str to ndarray
        The per-point data beside the coordinates: ``"normals"`` (n, 3), ``"rgb"``
        (n, 3), ``"intensity"`` (n,), other columns by name; shape (n,) for one
        number per point, (n, k) for k.

    Raises
    ------
    ValueError
        A malformed file, naming the file and the line (or byte offset).
    OSError
        The file cannot be read.

    Examples
    --------
    >>> import os, tempfile, tetflip
    >>> path = os.path.join(tempfile.mkdtemp(), "p.xyz")
    >>> _ = open(path, "w").write("x y z nx ny nz\\n0 0 0 0 0 1\\n1 0 0 0 0 1\\n")
    >>> points, data = tetflip.read_points(path)
    >>> points.shape, data["normals"].shape
    ((2, 3), (2, 3))
    """
    pts, data, notes = _tetflip.read_points(os.fspath(path), format, columns, bool(skip_non_finite))
    for note in notes:
        warnings.warn(f"{os.fspath(path)}: {note}", stacklevel=2)
    return pts, {name: (a[:, 0] if a.shape[1] == 1 else a) for name, a in data}
