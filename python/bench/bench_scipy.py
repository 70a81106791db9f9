#!/usr/bin/env python3
"""Benchmark tetflip against scipy: Delaunay construction, find_simplex, and linear
interpolation (LinearNDInterpolator, griddata) on uniform random points in the unit cube.

Not a test. Usage:

    python python/bench/bench_scipy.py                    # sizes 1e5 and 1e6, up to --max-n
    python python/bench/bench_scipy.py --max-n 100000     # skip the 1e6 runs
    python python/bench/bench_scipy.py --sizes 10000 100000 --queries 1000000 --json out.json

Prints a Markdown table (seconds, best of --repeat runs; ratio = scipy / tetflip, so > 1
means tetflip is faster).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import numpy as np


def best(fn, repeat):
    times = []
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000])
    ap.add_argument("--max-n", type=int, default=1_000_000, help="skip sizes above this")
    ap.add_argument("--queries", type=int, default=100_000, help="query points for find_simplex / interpolation")
    ap.add_argument(
        "--griddata-max-n", type=int, default=200_000, help="skip griddata (which re-triangulates) above this n"
    )
    ap.add_argument(
        "--scipy-transform-max-n",
        type=int,
        default=200_000,
        help="skip timing scipy's transform (minutes at 1e6) above this n",
    )
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-scipy", action="store_true", help="time tetflip only")
    ap.add_argument("--json", help="also write the results to this file")
    args = ap.parse_args(argv)

    import tetflip
    from tetflip.interpolate import LinearNDInterpolator, griddata

    if not args.no_scipy:
        import scipy
        import scipy.interpolate as si
        import scipy.spatial as ss

    rows = []
    info = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.system()} {platform.release()}",
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "scipy": None if args.no_scipy else scipy.__version__,
        "tetflip": tetflip.__version__,
    }
    rng = np.random.default_rng(args.seed)
    for n in args.sizes:
        if n > args.max_n:
            print(f"# skipping n={n} (> --max-n {args.max_n})", file=sys.stderr)
            continue
        pts = rng.random((n, 3))
        vals = np.sin(6 * pts[:, 0]) + pts[:, 1] * pts[:, 2]
        q = rng.random((args.queries, 3))

        def row(task, t_tf, t_sp):
            r = {"n": n, "task": task, "tetflip_s": t_tf, "scipy_s": t_sp}
            rows.append(r)
            ratio = "" if t_sp is None else f"{t_sp / t_tf:.2f}"
            sp = "" if t_sp is None else f"{t_sp:.3f}"
            print(f"| {n:>9,} | {task:<34} | {t_tf:>9.3f} | {sp:>9} | {ratio:>6} |", flush=True)

        print("\n| n | task | tetflip (s) | scipy (s) | scipy/tetflip |\n|---:|---|---:|---:|---:|", flush=True)
        t_tf, tri = best(lambda: tetflip.Delaunay(pts), args.repeat)
        t_sp, stri = (None, None) if args.no_scipy else best(lambda: ss.Delaunay(pts), args.repeat)
        row("Delaunay(points)", t_tf, t_sp)
        t_tf, _ = best(lambda: tri.transform, 1)
        skip_tf = args.no_scipy or n > args.scipy_transform_max_n
        t_sp = None if skip_tf else best(lambda: stri.transform, 1)[0]
        row("transform (first access)", t_tf, t_sp)
        t_tf, _ = best(lambda: tri.vertex_neighbor_vertices, 1)
        t_sp = None if args.no_scipy else best(lambda: stri.vertex_neighbor_vertices, 1)[0]
        row("vertex_neighbor_vertices", t_tf, t_sp)
        t_tf, _ = best(lambda: tri.find_simplex(q), args.repeat)
        t_sp = None if args.no_scipy else best(lambda: stri.find_simplex(q), args.repeat)[0]
        row(f"find_simplex({args.queries:,} pts)", t_tf, t_sp)
        t_tf, _ = best(lambda: LinearNDInterpolator(tri, vals)(q), args.repeat)
        t_sp = None if args.no_scipy else best(lambda: si.LinearNDInterpolator(stri, vals)(q), args.repeat)[0]
        row(f"LinearND(prebuilt tri)({args.queries:,})", t_tf, t_sp)
        if n <= args.griddata_max_n:
            t_tf, _ = best(lambda: griddata(pts, vals, q), args.repeat)
            t_sp = None if args.no_scipy else best(lambda: si.griddata(pts, vals, q, method="linear"), args.repeat)[0]
            row(f"griddata(n pts -> {args.queries:,})", t_tf, t_sp)
        del tri, stri

    print("\n" + json.dumps(info))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"info": info, "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
