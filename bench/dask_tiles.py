"""tetflip.distributed against single-machine tetflip, side by side (a benchmark, not a test).

    python bench/dask_tiles.py equality          # 10^6 uniform and the 60^3 grid, 2 and 8 tiles
    python bench/dask_tiles.py time N [TILES..]  # distributed (2 workers) vs single machine at N
    python bench/dask_tiles.py memory N DIR      # N points as .npy shards, 2 workers with a memory
                                                  # limit, tetrahedra written as Parquet shards

Runs on a LocalCluster of 2 worker processes (one thread each); prints one JSON line
per measurement. Timings are medians of --repeat runs (default 3).
"""

import json
import os
import sys
import time

import numpy as np

import tetflip
import tetflip.distributed as td


def canon(t):
    t = np.sort(np.asarray(t, dtype=np.int64), axis=1)
    return t[np.lexsort(t.T[::-1])]


def cluster(memory_limit="auto"):
    from dask.distributed import Client, LocalCluster

    c = LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        memory_limit=memory_limit,
    )
    return c, Client(c)


def report(**kw):
    print(json.dumps(kw), flush=True)


def grid(n):
    a = np.arange(float(n))
    return np.stack(np.meshgrid(a, a, a, indexing="ij"), axis=-1).reshape(-1, 3)


def equality():
    cl, client = cluster()
    cases = [
        ("uniform 1e6", np.random.default_rng(0).random((1_000_000, 3))),
        ("grid 60^3", grid(60)),
    ]
    for name, pts in cases:
        ref = canon(tetflip.Delaunay(pts, ties="pull").simplices)
        for tiles in (2, 8):
            dt = td.triangulate(pts, client=client, tiles=tiles)
            got = dt.compute()
            equal = bool(np.array_equal(canon(got), ref))
            cert = tetflip.certify(pts, got)
            s = dt.stats
            report(
                case=name,
                tiles=tiles,
                tetrahedra=len(got),
                equal_to_single_machine=equal,
                certificate_valid=bool(cert.valid),
                certificate_delaunay=bool(cert.delaunay),
                rounds=s.rounds,
                new_per_round=s.new_per_round,
                exchanged_fraction=round(s.exchanged_fraction, 4),
                seconds_distributed=round(s.seconds, 2),
            )
    client.close()
    cl.close()


def timing(n, tiles_list, repeat):
    cl, client = cluster()
    pts = np.random.default_rng(0).random((n, 3))
    for threads in (1, 2):
        ts = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            tetflip.Delaunay(pts, ties="pull", workers=threads)
            ts.append(time.perf_counter() - t0)
        report(
            n=n,
            what=f"single machine, {threads} thread(s)",
            median_seconds=round(float(np.median(ts)), 3),
            runs=ts,
        )
    for tiles in tiles_list:
        ts, last = [], None
        for _ in range(repeat):
            t0 = time.perf_counter()
            last = td.triangulate(pts, client=client, tiles=tiles)
            ts.append(time.perf_counter() - t0)
        s = last.stats
        report(
            n=n,
            what=f"distributed, 2 workers, {tiles} tiles (tetrahedra left on the workers)",
            median_seconds=round(float(np.median(ts)), 3),
            runs=[round(x, 3) for x in ts],
            rounds=s.rounds,
            new_per_round=s.new_per_round,
            exchanged_fraction=round(s.exchanged_fraction, 4),
            phase_seconds=s.phase_seconds,
            tile_seconds_per_round=[[round(x, 2) for x in t] for t in s.tile_seconds],
            tile_peak_rss_mb=[round(x / 2**20) for x in s.tile_peak_rss],
        )
        del last
    client.close()
    cl.close()


def memory(n, directory, tiles, limit):
    os.makedirs(directory, exist_ok=True)
    rng = np.random.default_rng(7)
    shards = []
    per = 1_000_000
    for k in range(0, n, per):
        path = os.path.join(directory, f"points-{k // per:04d}.npy")
        if not os.path.exists(path):
            np.save(path, rng.random((min(per, n - k), 3)))
        shards.append(path)
    cl, client = cluster(memory_limit=limit)
    t0 = time.perf_counter()
    dt = td.triangulate(shards, client=client, tiles=tiles, keep_engines=False)
    t_tri = time.perf_counter() - t0
    out = dt.to_parquet(os.path.join(directory, "tets"))
    t_all = time.perf_counter() - t0
    s = dt.stats
    report(
        n=n,
        what=f"distributed, 2 workers with memory_limit={limit}, {tiles} tiles, .npy shards in, Parquet out",
        seconds_triangulate=round(t_tri, 2),
        seconds_with_parquet=round(t_all, 2),
        tetrahedra=dt.nsimplex,
        shards_written=len(out),
        rounds=s.rounds,
        new_per_round=s.new_per_round,
        exchanged_fraction=round(s.exchanged_fraction, 4),
        phase_seconds=s.phase_seconds,
        tile_peak_rss_mb=[round(x / 2**20) for x in s.tile_peak_rss],
    )
    client.close()
    cl.close()


if __name__ == "__main__":
    args = sys.argv[1:]
    repeat = 3
    if "--repeat" in args:
        i = args.index("--repeat")
        repeat = int(args[i + 1])
        del args[i : i + 2]
    if args[0] == "equality":
        equality()
    elif args[0] == "time":
        timing(int(float(args[1])), [int(x) for x in args[2:]] or [2, 4, 8], repeat)
    elif args[0] == "memory":
        memory(
            int(float(args[1])),
            args[2],
            int(args[3]) if len(args) > 3 else 16,
            args[4] if len(args) > 4 else "2GB",
        )
    else:
        sys.exit(__doc__)
