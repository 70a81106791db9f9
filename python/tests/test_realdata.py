"""The real scans of ../shared/realdata/orig read from their own formats, triangulated,
written as .vtu (with their per-point data) and read back with meshio."""

import os
import pathlib
import re

import numpy as np
import pytest

import tetflip


def _realdata():
    env = os.environ.get("TETFLIP_REALDATA")
    if env:
        return pathlib.Path(env)
    for up in pathlib.Path(__file__).resolve().parents:
        d = up / "shared" / "realdata"
        if (d / "SOURCES.md").is_file():
            return d
    return None


REAL = _realdata()


def _sources():
    rows = []
    for line in (REAL / "SOURCES.md").read_text().splitlines():
        m = re.match(r"\| `([^`]+)` \| \d+ \| (\d+) \| (\d+) \|", line)
        if m:
            rows.append((m.group(1), int(m.group(2)), int(m.group(3))))
    return rows


@pytest.mark.skipif(REAL is None, reason="no ../shared/realdata beside the checkout")
def test_every_real_scan_round_trips_through_meshio(tmp_path):
    meshio = pytest.importorskip("meshio")
    rows = _sources()
    assert len(rows) >= 7
    for name, npoints, dups in rows:
        points, data = tetflip.read_points(REAL / "orig" / name)
        assert points.shape == (npoints, 3), name
        tri = tetflip.triangulate(points)
        assert tri.stats.n_duplicates == dups, name
        assert tri.verify().delaunay, name
        out = tmp_path / f"{name}.vtu"
        tri.write(out, point_data=data)
        m = meshio.read(out)
        np.testing.assert_array_equal(m.points, points, err_msg=name)
        tets = m.cells_dict["tetra"]
        assert {tuple(t) for t in tets} == {tuple(t) for t in tri.simplices}, name
        for key, values in data.items():
            np.testing.assert_array_equal(np.asarray(m.point_data[key]).reshape(values.shape), values, err_msg=name)
        assert np.asarray(m.cell_data_dict["radius_ratio"]["tetra"]).size == len(tri.simplices)


def test_read_points_formats_and_errors(tmp_path):
    p = tmp_path / "c.csv"
    p.write_text("id,X,Y,Z,intensity\n1,0,0,0,5\n2,1,0,0,6\n3,0,1,0,7\n4,nan,0,1,8\n")
    with pytest.raises(ValueError, match=r"c\.csv:5: non-finite coordinate \"nan\""):
        tetflip.read_points(p)
    with pytest.warns(UserWarning, match="skipped 1 point with a non-finite coordinate"):
        pts, data = tetflip.read_points(p, skip_non_finite=True)
    assert pts.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert data["intensity"].tolist() == [5, 6, 7] and data["id"].tolist() == [1, 2, 3]
    with pytest.warns(UserWarning, match="skipped 1 point"):
        pts2, _ = tetflip.read_points(p, columns="2,3,4", skip_non_finite=True)
    np.testing.assert_array_equal(pts, pts2)
    np.save(tmp_path / "a.npy", np.arange(12.0).reshape(4, 3))
    pts, data = tetflip.read_points(tmp_path / "a.npy")
    assert pts[3].tolist() == [9, 10, 11] and data == {}
    with pytest.raises(ValueError, match="unknown input format"):
        tetflip.read_points(p, format="dwg")
    with pytest.raises(OSError):
        tetflip.read_points(tmp_path / "missing.ply")
