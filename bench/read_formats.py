"""Reading speed of every point format against the triangulation.

    python bench/read_formats.py [--n 10000000] [--dir /tmp/tetflip-read] [--repeat 3]
                                 [--bin target/release/tetflip]

Writes N uniform points with `tetflip gen` as .xyz, .ply (binary), .pcd (binary),
.npy and (here, with numpy) LAS 1.2, reads each with `tetflip info --json`
(its `read_seconds`: the reader alone, file already in the page cache after the
first run; best of --repeat), and triangulates the .npy once with `--stats` for
the construction time (tinit + tim). Prints a Markdown table: the read time of
each format and its share of the construction time.
"""

import argparse
import json
import os
import struct
import subprocess
import sys

import numpy as np


def write_las(path, pts, scale=1e-9):
    """LAS 1.2, point format 0, integer coordinates round(p / scale)."""
    n = len(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    raw = np.round(pts / scale).astype("<i4")
    head = b"LASF" + struct.pack(
        "<HH16sBB32s32sHHHIIBHI5I",
        0,
        0,
        b"\0" * 16,
        1,
        2,
        b"tetflip bench",
        b"tetflip bench",
        1,
        2026,
        227,
        227,
        0,
        0,
        20,
        n,
        n,
        0,
        0,
        0,
        0,
    )
    head += struct.pack(
        "<12d",
        scale,
        scale,
        scale,
        0.0,
        0.0,
        0.0,
        hi[0],
        lo[0],
        hi[1],
        lo[1],
        hi[2],
        lo[2],
    )
    assert len(head) == 227, len(head)
    rec = np.zeros(
        n,
        dtype=[
            ("x", "<i4"),
            ("y", "<i4"),
            ("z", "<i4"),
            ("i", "<u2"),
            ("f", "u1"),
            ("c", "u1"),
            ("a", "i1"),
            ("u", "u1"),
            ("s", "<u2"),
        ],
    )
    rec["x"], rec["y"], rec["z"] = raw[:, 0], raw[:, 1], raw[:, 2]
    with open(path, "wb") as f:
        f.write(head)
        f.write(rec.tobytes())


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: {r.stderr}")
    return r.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=float, default=1e7)
    ap.add_argument("--dir", default="/tmp/tetflip-read")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--bin", default="target/release/tetflip")
    ap.add_argument("--threads", type=int, default=0)
    a = ap.parse_args()
    n = int(a.n)
    os.makedirs(a.dir, exist_ok=True)
    files = []
    for ext in ["xyz", "ply", "pcd", "npy"]:
        p = os.path.join(a.dir, f"u{n}.{ext}")
        if not os.path.exists(p):
            run([a.bin, "gen", "uniform", "-n", str(n), "-o", p])
        files.append(p)
    las = os.path.join(a.dir, f"u{n}.las")
    if not os.path.exists(las):
        pts = np.load(files[3])
        write_las(las, pts)
    files.append(las)
    stats = json.loads(
        run(
            [
                a.bin,
                "triangulate",
                files[3],
                "-o",
                os.path.join(a.dir, "t.node"),
                "--stats",
                "--threads",
                str(a.threads),
            ]
        )
    )
    build = stats["tinit"] + stats["tim"]
    print(
        f"{n} uniform points; construction (tinit + tim, --threads {a.threads}): {build:.2f} s\n"
    )
    print(
        "| format | file size | read (best of %d) | share of construction |" % a.repeat
    )
    print("|---|---:|---:|---:|")
    for p in files:
        best = min(
            json.loads(run([a.bin, "info", p, "--json"]))["read_seconds"]
            for _ in range(a.repeat)
        )
        size = os.path.getsize(p) / 2**20
        print(
            f"| {os.path.splitext(p)[1]} | {size:.0f} MiB | {best:.2f} s | {100 * best / build:.0f}% |"
        )


if __name__ == "__main__":
    main()
