"""tetflip.distributed on a LocalCluster of two worker processes: the merged result is
the single-machine triangulation (ties="pull") tetrahedron for tetrahedron, on general
and degenerate input, from every kind of source, and after a worker is killed."""

import os
import signal
import time

import numpy as np
import pytest

import tetflip

distributed = pytest.importorskip("dask.distributed")
da = pytest.importorskip("dask.array")
td = pytest.importorskip("tetflip.distributed")


def canon(tets):
    """Rows sorted within and among themselves: a triangulation as a set."""
    t = np.sort(np.asarray(tets, dtype=np.int64), axis=1)
    return t[np.lexsort(t.T[::-1])]


def single(points):
    return canon(tetflip.Delaunay(points, ties="pull").simplices)


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=40
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def grid(n):
    a = np.arange(float(n))
    return np.stack(np.meshgrid(a, a, a, indexing="ij"), axis=-1).reshape(-1, 3)


def cospherical(r):
    """Every integer point on the sphere of radius r: all co-spherical."""
    a = np.arange(-r, r + 1)
    x, y, z = np.meshgrid(a, a, a, indexing="ij")
    on = x * x + y * y + z * z == r * r
    return np.stack([x[on], y[on], z[on]], axis=1).astype(float)


@pytest.mark.parametrize("tiles", [2, 8])
def test_uniform_points_equal_the_single_machine_result(client, tiles):
    pts = np.random.default_rng(1).random((20_000, 3))
    dt = td.triangulate(pts, client=client, tiles=tiles)
    got = dt.compute()
    assert got.dtype == np.int32 and got.shape[1] == 4
    assert np.array_equal(canon(got), single(pts))
    cert = tetflip.certify(pts, got)
    assert cert.valid and cert.delaunay and cert.reoriented == 0
    s = dt.stats
    assert s.tiles == tiles and s.rounds >= 2 and s.new_per_round[-1] == 0
    assert sum(s.tile_points) == len(pts) and sum(s.tile_tetrahedra) == len(got) == dt.nsimplex
    assert 0 < s.exchanged_fraction < tiles - 1
    assert set(s.phase_seconds) == {"split", "partition", "exchange", "merge"}
    assert all(len(x) == s.rounds for x in s.tile_seconds) and min(s.tile_peak_rss) > 0


@pytest.mark.parametrize("tiles", [2, 8])
def test_a_grid_equals_the_single_machine_result(client, tiles):
    # Every cube's eight corners are co-spherical: only a tie rule that every tile
    # applies alike (keyed by the coordinates) makes the tiles agree.
    pts = grid(14)
    got = td.triangulate(pts, client=client, tiles=tiles).compute()
    assert np.array_equal(canon(got), single(pts))
    assert tetflip.certify(pts, got).delaunay


def test_cospherical_points_and_duplicates(client):
    rng = np.random.default_rng(3)
    sphere = cospherical(9)
    rows = rng.permutation(len(sphere))
    pts = np.concatenate([sphere[rows], sphere[rows[:40]]])  # 40 duplicates, later indices
    pts = pts[rng.permutation(len(pts))]
    got = td.triangulate(pts, client=client, tiles=4).compute()
    want = tetflip.Delaunay(pts, ties="pull")
    assert np.array_equal(canon(got), canon(want.simplices))
    # Duplicates are represented by their first occurrence, as in Delaunay.
    assert len(np.unique(got)) == len(sphere)


def test_every_source_gives_the_same_result(client, tmp_path):
    pts = np.random.default_rng(4).normal(size=(12_000, 3))
    want = single(pts)
    dask_arr = da.from_array(pts, chunks=(2_500, 3))
    got = td.triangulate(dask_arr, client=client, tiles=3)
    assert np.array_equal(canon(got.compute()), want)
    lazy = got.simplices
    assert isinstance(lazy, da.Array) and lazy.shape == (got.nsimplex, 4)
    assert np.array_equal(canon(lazy.compute()), want)

    paths = []
    for k, part in enumerate(np.array_split(pts, 3)):
        paths.append(str(tmp_path / f"shard{k}.npy"))
        np.save(paths[-1], part)
    assert np.array_equal(canon(td.triangulate(paths, client=client, tiles=3).compute()), want)

    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    ppaths = []
    for k, part in enumerate(np.array_split(pts, 2)):
        ppaths.append(str(tmp_path / f"shard{k}.parquet"))
        pq.write_table(pa.table({"x": part[:, 0], "y": part[:, 1], "z": part[:, 2]}), ppaths[-1])
    dt = td.triangulate(ppaths, client=client, tiles=3)
    assert np.array_equal(canon(dt.compute()), want)

    out = dt.to_parquet(str(tmp_path / "tets"))
    assert len(out) == 3 and all(os.path.basename(p).startswith("part-") for p in out)
    back = np.concatenate(
        [np.column_stack([pq.read_table(p).column(f"v{k}").to_numpy() for k in range(4)]) for p in out]
    )
    assert np.array_equal(canon(back), want)
    assert not [f for f in os.listdir(tmp_path / "tets") if ".tmp" in f]


def test_bad_input_is_a_clear_error(client, tmp_path):
    pts = np.random.default_rng(5).random((5_000, 3))
    pts[1234, 1] = np.nan
    with pytest.raises(ValueError, match="point 1234 is not finite"):
        td.triangulate(pts, client=client, tiles=2)
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        td.triangulate(np.zeros((10, 2)), client=client)
    with pytest.raises(ValueError, match="must be .npy or .parquet"):
        td.triangulate([str(tmp_path / "points.csv")], client=client)
    with pytest.raises(ValueError, match="at least 4 points"):
        td.triangulate(np.zeros((3, 3)), client=client)


def test_a_worker_killed_mid_run_changes_nothing():
    # A cluster of its own: one of its two worker processes is killed (SIGKILL)
    # after the first round; its nanny restarts it, Dask recomputes the lost
    # results from their lineage, and the tiles whose engines went with it
    # rebuild them. The result is the same.
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=50
    )
    client = distributed.Client(cluster)
    try:
        pts = np.random.default_rng(6).random((15_000, 3))
        pids = client.run(os.getpid)
        victim = sorted(pids.values())[0]
        killed = []

        def kill_after_first_round(r):
            if r == 0:
                os.kill(victim, signal.SIGKILL)
                killed.append(time.time())

        dt = td.triangulate(pts, client=client, tiles=4, on_round=kill_after_first_round)
        assert killed
        assert np.array_equal(canon(dt.compute()), single(pts))
        assert victim not in client.run(os.getpid).values()
    finally:
        client.close()
        cluster.close()
