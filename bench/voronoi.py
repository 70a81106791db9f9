"""Voronoi benchmark: tetflip.voronoi_cells / tetflip.Voronoi against voro++
(pyvoro-mmalahe), freud (periodic, float32 inputs) and scipy.spatial.Voronoi,
uniform points in the unit box, clipped and periodic.

    python bench/voronoi.py [--sizes 100000 1000000] [--peers-max 100000]
    python bench/voronoi.py --only measures     (cells with and without polyhedra, box and periodic)

Prints a Markdown table (median of --repeat runs; peers run once at sizes up to
--peers-max, they take minutes beyond). Each row's volumes are checked: the cells
sum to the box within 1e-12, and tetflip's equal voro++'s within 1e-9 relative.
"""

import argparse
import statistics
import time

import numpy as np

import tetflip


def timed(f, repeat):
    out, ts = None, []
    for _ in range(repeat):
        # The last result is dropped first: two 10^6-cell outputs (1.4 GB each)
        # alive at once make the timing depend on the allocator's state.
        out = None
        t = time.perf_counter()
        out = f()
        ts.append(time.perf_counter() - t)
    return out, statistics.median(ts)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000])
    ap.add_argument("--peers-max", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only", choices=["triclinic", "measures"], help="run only these rows")
    a = ap.parse_args()
    print("| n | tool | what | threads | time (s) | cells/s |")
    print("|---|---|---|---|---|---|")
    for n in a.sizes:
        pts = np.random.default_rng(n).random((n, 3))
        rows = []
        if a.only is not None:
            {"triclinic": triclinic, "measures": measures}[a.only](n, a.repeat, rows)
            for tool, what, threads, t in rows:
                print(f"| {n:.0e} | {tool} | {what} | {threads} | {t:.2f} | {n / t:,.0f} |")
            continue
        # Each run's predecessor is dropped first (see `timed`), across the thread
        # counts too: the two-thread row was 1.1 s slower at 10^6 with the
        # one-thread output still alive.
        cells = None
        for workers in (1, 2):
            cells = None
            cells, t = timed(lambda: tetflip.voronoi_cells(pts, [0, 0, 0, 1, 1, 1], workers=workers), a.repeat)
            assert abs(cells.volumes.sum() - 1.0) < 1e-12
            rows.append(("tetflip.voronoi_cells", "cells in the box, volumes", workers, t))
        for workers in (1, 2):
            _, t = timed(lambda: tetflip.Voronoi(pts, workers=workers), a.repeat)
            rows.append(("tetflip.Voronoi", "unbounded diagram (+ volumes)", workers, t))
        if n <= a.peers_max:
            try:
                import pyvoro

                theirs, t = timed(lambda: pyvoro.compute_voronoi(pts.tolist(), [[0, 1], [0, 1], [0, 1]], 0.05), 1)
                vol = np.array([c["volume"] for c in theirs])
                # pyvoro's cells as Python dicts take ~22 GB at 10^5: each set is
                # dropped once its volumes are read, before the next is built.
                theirs = None
                assert np.abs(vol - cells.volumes).max() <= 1e-9 * vol.min()
                rows.append(("voro++ (pyvoro-mmalahe 1.3.4)", "cells in the box, volumes", 1, t))
            except ImportError:
                pass
            import scipy
            import scipy.spatial

            _, t = timed(lambda: scipy.spatial.Voronoi(pts), 1)
            rows.append((f"scipy.spatial.Voronoi {scipy.__version__}", "unbounded diagram", 1, t))
        for workers in (1, 2):
            cells = None
            cells, t = timed(lambda: tetflip.voronoi_cells(pts, [0, 0, 0, 1, 1, 1], periodic=True, workers=workers), a.repeat)
            assert abs(cells.volumes.sum() - 1.0) < 1e-12
            rows.append(("tetflip.voronoi_cells periodic=True", "periodic cells, volumes", workers, t))
        try:
            import freud

            box = freud.box.Box.cube(1.0)
            centred = (pts - 0.5).astype(np.float32)
            for workers in (1, 2):
                freud.parallel.set_num_threads(workers)
                vor = freud.locality.Voronoi()
                _, t = timed(lambda: vor.compute((box, centred)), a.repeat)
                assert abs(vor.volumes.sum() - 1.0) < 1e-4
                rows.append((f"freud {freud.__version__} (float32)", "periodic cells, volumes", workers, t))
        except ImportError:
            pass
        if n <= a.peers_max:
            try:
                import pyvoro

                per = [[0, 1], [0, 1], [0, 1]]
                theirs, t = timed(lambda: pyvoro.compute_voronoi(pts.tolist(), per, 0.05, periodic=[True] * 3), 1)
                vol = np.array([c["volume"] for c in theirs])
                theirs = None
                assert np.abs(vol - cells.volumes).max() <= 1e-9 * vol.min()
                rows.append(("voro++ (pyvoro-mmalahe 1.3.4)", "periodic cells, volumes", 1, t))
            except ImportError:
                pass
        triclinic(n, a.repeat, rows)
        for tool, what, threads, t in rows:
            print(f"| {n:.0e} | {tool} | {what} | {threads} | {t:.2f} | {n / t:,.0f} |")


def measures(n, repeat, rows):
    """Cells in the unit box, then periodic, with their polyhedra and without
    (polyhedra=False: volumes, neighbours and face areas alone), the two
    interleaved run by run."""
    pts = np.random.default_rng(n).random((n, 3))
    box = [0, 0, 0, 1, 1, 1]
    for periodic, what in ((False, "cells in the box"), (True, "periodic cells")):
        for workers in (1, 2):
            ts = {True: [], False: []}
            vols = {}
            for _ in range(repeat):
                for poly in (True, False):
                    c = None
                    t = time.perf_counter()
                    c = tetflip.voronoi_cells(pts, box, periodic, workers=workers, polyhedra=poly)
                    ts[poly].append(time.perf_counter() - t)
                    vols[poly] = c.volumes
                    assert abs(c.volumes.sum() - 1.0) < 1e-12
                    c = None
            assert np.abs(vols[True] - vols[False]).max() <= 1e-12
            name = "tetflip.voronoi_cells" + (" periodic=True" if periodic else "")
            rows.append((name, f"{what}, polyhedra", workers, statistics.median(ts[True])))
            rows.append((name + " polyhedra=False", f"{what}, measures alone", workers, statistics.median(ts[False])))


def triclinic(n, repeat, rows):
    """Periodic cells in a triclinic box (freud's Box(1, 1, 1, 0.2, -0.1, 0.15)), tetflip
    and freud on the same points (float32 values, as freud takes them)."""
    try:
        import freud
    except ImportError:
        return
    box = freud.box.Box(1.0, 1.0, 1.0, 0.2, -0.1, 0.15)
    pts = np.asarray(box.make_absolute(np.random.default_rng(n + 1).random((n, 3))), dtype=np.float32)
    m = box.to_matrix()
    lo = -(m[:, 0] + m[:, 1] + m[:, 2]) / 2
    tilt = [m[0, 1], m[0, 2], m[1, 2]]
    ours = None
    for workers in (1, 2):
        ours = None
        ours, t = timed(
            lambda: tetflip.voronoi_cells(pts.astype(np.float64), (lo, lo + 1.0), periodic=True, tilt=tilt, workers=workers),
            repeat,
        )
        assert abs(ours.volumes.sum() - 1.0) < 1e-12
        rows.append(("tetflip.voronoi_cells tilt=...", "triclinic periodic cells, volumes", workers, t))
    for workers in (1, 2):
        freud.parallel.set_num_threads(workers)
        vor = freud.locality.Voronoi()
        _, t = timed(lambda: vor.compute((box, pts)), repeat)
        # freud computes in float32 (its cells sum to 1 - 2e-11 at 10^5, 1 + 1.6e-10
        # at 10^6): small cells differ by up to 2.2e-4 relative (the worst, at 10^6,
        # checked by brute force: ours has every vertex equidistant from four images).
        assert (np.abs(vor.volumes - ours.volumes) <= 1e-3 * ours.volumes).all()
        rows.append((f"freud {freud.__version__} (float32)", "triclinic periodic cells, volumes", workers, t))


if __name__ == "__main__":
    main()
