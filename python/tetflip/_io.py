"""Compact writers for the CLI's output formats: TetGen .node/.ele/.neigh/.face, VTK .vtu."""

from __future__ import annotations

import os
from typing import Any, List, Union

import numpy as np

BANNER = "# written by tetflip"


def _node(path: str, points: np.ndarray) -> None:
    with open(path, "w", encoding="ascii") as f:
        f.write(f"{BANNER}\n{len(points)} 3 0 0\n")
        for i, p in enumerate(points.tolist()):
            f.write(f"{i} {p[0]!r} {p[1]!r} {p[2]!r}\n")


def _ints(path: str, header: str, arr: np.ndarray) -> None:
    with open(path, "w", encoding="ascii") as f:
        f.write(f"{BANNER}\n{header}\n")
        if len(arr):
            idx = np.arange(len(arr), dtype=np.int64).reshape(-1, 1)
            np.savetxt(f, np.hstack([idx, arr.astype(np.int64)]), fmt="%d")


def _vtu(path: str, points: np.ndarray, tets: np.ndarray) -> None:
    n, m = len(points), len(tets)
    with open(path, "w", encoding="ascii") as f:
        f.write('<?xml version="1.0"?>\n<!-- written by tetflip -->\n')
        f.write('<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">\n')
        f.write(f'  <UnstructuredGrid>\n    <Piece NumberOfPoints="{n}" NumberOfCells="{m}">\n')
        f.write("      <Points>\n")
        f.write('        <DataArray type="Float64" Name="Points" NumberOfComponents="3" format="ascii">\n')
        for p in points.tolist():
            f.write(f"          {p[0]!r} {p[1]!r} {p[2]!r}\n")
        f.write("        </DataArray>\n      </Points>\n      <Cells>\n")
        f.write('        <DataArray type="Int64" Name="connectivity" format="ascii">\n')
        if m:
            np.savetxt(f, tets.astype(np.int64), fmt="          %d %d %d %d")
        f.write("        </DataArray>\n")
        f.write('        <DataArray type="Int64" Name="offsets" format="ascii">\n')
        off = 4 * np.arange(1, m + 1, dtype=np.int64)
        for a in range(0, m, 16):
            f.write("          " + " ".join(map(str, off[a : a + 16].tolist())) + "\n")
        f.write("        </DataArray>\n")
        f.write('        <DataArray type="UInt8" Name="types" format="ascii">\n')
        for a in range(0, m, 32):
            f.write("          " + " ".join(["10"] * (min(a + 32, m) - a)) + "\n")
        f.write("        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n")


def write_mesh(tri: Any, path: Union[str, "os.PathLike[str]"], neigh: bool = False, face: bool = False) -> List[str]:
    """Write `tri` to `path` (see :meth:`tetflip.Triangulation.write`)."""
    path = os.fspath(path)
    stem, ext = os.path.splitext(path)
    ext = ext.lower()
    if ext == ".vtu":
        if neigh or face:
            raise ValueError("neigh and face need TetGen output (.node or .ele)")
        _vtu(path, tri.points, tri.simplices)
        return [path]
    if ext in (".node", ".ele"):
        out = [stem + ".node", stem + ".ele"]
        _node(out[0], tri.points)
        _ints(out[1], f"{tri.nsimplex} 4 0", tri.simplices)
        if neigh:
            out.append(stem + ".neigh")
            _ints(out[-1], f"{tri.nsimplex} 4", tri.neighbors)
        if face:
            out.append(stem + ".face")
            hull = tri.convex_hull
            _ints(out[-1], f"{len(hull)} 0", hull)
        return out
    raise ValueError(f"{path}: unknown output type {ext or '(none)'}; use .node, .ele or .vtu")
