"""Every mesh writer, read back by an independent reader: meshio for
.vtu/.vtk/.msh/.mesh/TetGen, numpy for .npz, and, where their wheels are installed
(TETFLIP_TEST_READERS=1 bash scripts/test-python.sh), VTK's own readers for .vtu/.vtk
and Gmsh itself for .msh/.mesh. Points must come back bit for bit, cells as the same set of positively
oriented tetrahedra, and the cell and point data as the same arrays."""

import itertools
import os
import signal

import meshio
import numpy as np
import pytest

import tetflip

CASES = [
    ("vtu", "binary"),
    ("vtu", "zlib"),
    ("vtu", "base64"),
    ("vtu", "ascii"),
    ("vtk", "binary"),
    ("vtk", "ascii"),
    ("msh", "binary"),
    ("msh", "ascii"),
    ("mesh", None),
    ("npz", None),
    ("ele", None),
]
WITH_FIELDS = {"vtu", "vtk", "msh", "npz"}
QUALITY = ["volume", "min_solid_angle", "radius_ratio"]

# The 12 even permutations of (0, 1, 2, 3): the orderings with the same orientation.
EVEN = [
    p for p in itertools.permutations(range(4)) if sum(p[i] > p[j] for i in range(4) for j in range(i + 1, 4)) % 2 == 0
]


def oriented(tets):
    """The tetrahedra as a set of orientation classes (smallest even permutation)."""
    return {min(tuple(int(t[k]) for k in p) for p in EVEN) for t in tets}


def dets(points, tets):
    a, b, c, d = (points[tets[:, k]] for k in range(4))
    return np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a))


@pytest.fixture(scope="module")
def tri():
    rng = np.random.default_rng(7)
    # Unrounded coordinates (ascii must round-trip them exactly), a duplicate point.
    pts = rng.random((300, 3)) * [1.0, 2.0, 0.5] + [3.0, -1.0, 1e-3]
    pts = np.vstack([pts, pts[:1]])
    return tetflip.triangulate(pts)


@pytest.fixture(scope="module")
def point_data(tri):
    n = len(tri.points)
    return {"rgb": np.arange(3 * n, dtype=float).reshape(n, 3) / 7.0, "intensity": np.linspace(-1.0, 1.0, n)}


@pytest.fixture(scope="module")
def reference(tri, point_data, tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "ref.npz"
    tri.write(out, point_data=point_data, cell_data={"label": np.arange(tri.nsimplex) % 5})
    with np.load(out) as z:
        return {k: z[k] for k in z.files}


def test_npz_contents(tri, reference):
    assert reference["points"].dtype == np.float64 and reference["tetrahedra"].dtype == np.int32
    np.testing.assert_array_equal(reference["points"], tri.points)
    np.testing.assert_array_equal(reference["tetrahedra"], tri.simplices)
    vol = reference["cell_data/volume"]
    assert vol.shape == (tri.nsimplex,)
    d = dets(tri.points, tri.simplices)
    assert (d > 0).all()
    np.testing.assert_allclose(vol, d / 6.0, rtol=1e-9)
    rho = reference["cell_data/radius_ratio"]
    assert ((rho > 0) & (rho <= 1)).all()
    msa = reference["cell_data/min_solid_angle"]
    assert ((msa > 0) & (msa < 0.56)).all()  # the regular tetrahedron's is acos(23/27) = 0.5513
    assert reference["point_data/rgb"].shape == (len(tri.points), 3)
    np.testing.assert_array_equal(reference["cell_data/label"], np.arange(tri.nsimplex) % 5)


def read_back(path):
    if path.endswith(".npz"):
        with np.load(path) as z:
            cd = {k[len("cell_data/") :]: z[k] for k in z.files if k.startswith("cell_data/")}
            pd = {k[len("point_data/") :]: z[k] for k in z.files if k.startswith("point_data/")}
            return z["points"], z["tetrahedra"], cd, pd
    m = meshio.read(path)
    assert [b.type for b in m.cells] == ["tetra"]
    cd = {k: v[0] for k, v in m.cell_data.items()}
    return m.points, m.cells[0].data, cd, dict(m.point_data)


@pytest.mark.parametrize("ext,encoding", CASES, ids=[f"{e}-{c}" for e, c in CASES])
def test_round_trip(tri, point_data, reference, tmp_path, ext, encoding):
    out = tri.write(
        tmp_path / f"m.{ext}",
        encoding=encoding,
        point_data=point_data,
        cell_data={"label": np.arange(tri.nsimplex) % 5},
    )
    points, cells, cd, pd = read_back(out[0])  # TetGen: meshio reads m.node with m.ele
    np.testing.assert_array_equal(points, tri.points)
    assert len(cells) == tri.nsimplex
    assert oriented(cells) == oriented(tri.simplices)
    assert (dets(np.asarray(points), np.asarray(cells, dtype=np.int64)) > 0).all()
    if ext in WITH_FIELDS:
        for name in QUALITY + ["label"]:
            np.testing.assert_array_equal(np.ravel(cd[name]), reference[f"cell_data/{name}"], err_msg=name)
        for name, v in point_data.items():
            got = np.asarray(pd[name]).reshape(v.shape)
            np.testing.assert_array_equal(got, v, err_msg=name)
    else:
        assert not (set(QUALITY) & set(cd))


def test_vtu_encodings_read_by_tetflip(tri, tmp_path):
    """tetflip's own .vtu reader (verify) reads every encoding it writes."""
    for enc in ["binary", "zlib", "base64", "ascii"]:
        path = tri.write(tmp_path / f"{enc}.vtu", encoding=enc)[0]
        m = meshio.read(path)
        c = tetflip.certify(m.points, m.cells[0].data)
        assert c.valid and c.delaunay, enc


def test_vtu_binary_is_smaller_than_ascii(tri, tmp_path):
    sizes = {e: os.path.getsize(tri.write(tmp_path / f"{e}.vtu", encoding=e)[0]) for e in ["binary", "zlib", "ascii"]}
    assert sizes["zlib"] < sizes["binary"] < sizes["ascii"]


def test_write_errors(tri, tmp_path):
    with pytest.raises(ValueError, match="cannot be written as ascii"):
        tri.write(tmp_path / "m.npz", encoding="ascii")
    with pytest.raises(ValueError, match="cannot be written as zlib"):
        tri.write(tmp_path / "m.msh", encoding="zlib")
    with pytest.raises(ValueError, match="unknown encoding"):
        tri.write(tmp_path / "m.vtu", encoding="xml")
    with pytest.raises(ValueError, match="TetGen"):
        tri.write(tmp_path / "m.vtk", neigh=True)
    with pytest.raises(ValueError, match="point_data"):
        tri.write(tmp_path / "m.vtu", point_data={"x": np.zeros(3)})
    with pytest.raises(ValueError, match="two cell fields"):
        tri.write(tmp_path / "m.vtu", cell_data={"volume": np.zeros(tri.nsimplex)})
    assert sorted(os.listdir(tmp_path)) == []


try:
    import vtk
except ImportError:  # not a CI dependency: TETFLIP_TEST_READERS=1 (scripts/test-python.sh)
    vtk = None


@pytest.mark.skipif(vtk is None, reason="the vtk wheel is not installed")
@pytest.mark.parametrize("ext,encoding", [c for c in CASES if c[0] in ("vtu", "vtk")])
def test_vtk_reader(tri, reference, tmp_path, ext, encoding):
    from vtk.util.numpy_support import vtk_to_numpy

    path = tri.write(tmp_path / f"m.{ext}", encoding=encoding)[0]
    reader = vtk.vtkXMLUnstructuredGridReader() if ext == "vtu" else vtk.vtkUnstructuredGridReader()
    if ext == "vtk":
        reader.ReadAllFieldsOn()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    np.testing.assert_array_equal(vtk_to_numpy(grid.GetPoints().GetData()), tri.points)
    cells = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, 4)
    assert oriented(cells) == oriented(tri.simplices)
    assert {grid.GetCellType(i) for i in range(grid.GetNumberOfCells())} == {10}
    for name in QUALITY:
        got = vtk_to_numpy(grid.GetCellData().GetArray(name))
        np.testing.assert_array_equal(got, reference[f"cell_data/{name}"])


try:
    import gmsh
except ImportError:  # not a CI dependency: TETFLIP_TEST_READERS=1 (scripts/test-python.sh)
    gmsh = None


@pytest.mark.skipif(gmsh is None, reason="the gmsh wheel is not installed")
@pytest.mark.parametrize("ext,encoding", [("msh", "binary"), ("msh", "ascii"), ("mesh", None)])
def test_gmsh_reader(tri, reference, tmp_path, ext, encoding):
    """Gmsh itself reads .msh and Medit .mesh: the same nodes and tetrahedra, every
    Jacobian positive (Gmsh's orientation), and the cell data as views (.msh)."""
    path = tri.write(tmp_path / f"m.{ext}", encoding=encoding)[0]
    # Gmsh installs its own SIGINT handler unless told not to; keep Python's (the
    # Ctrl-C tests of test_interrupt.py run after this file).
    handler = signal.getsignal(signal.SIGINT)
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(path)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        # Gmsh keeps every node of a .msh, only the used ones of a .mesh (the
        # duplicate point is dropped); tags are the 1-based indices written.
        assert len(tags) == (len(tri.points) if ext == "msh" else len(tri.points) - 1)
        at = {int(t): i for i, t in enumerate(tags)}
        types, _, nodes = gmsh.model.mesh.getElements(3)
        assert list(types) == [4]
        used = nodes[0].astype(np.int64)
        xyz = coords.reshape(-1, 3)[[at[int(t)] for t in used]]
        np.testing.assert_array_equal(xyz, tri.points[used - 1])
        assert oriented(used.reshape(-1, 4) - 1) == oriented(tri.simplices)
        _, dets, _ = gmsh.model.mesh.getJacobians(4, [0.25, 0.25, 0.25])
        assert len(dets) == tri.nsimplex and (np.asarray(dets) > 0).all()
        views = [gmsh.option.getString(f"View[{gmsh.view.getIndex(v)}].Name") for v in gmsh.view.getTags()]
        assert views == (QUALITY if ext == "msh" else [])
    finally:
        gmsh.finalize()
        signal.signal(signal.SIGINT, handler)
