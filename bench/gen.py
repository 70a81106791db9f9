"""Seeded input generators for the benchmark (bench/run.sh).

Writes FAMILY-N.bin (little-endian u64 count, then f64 x, y, z triples) and, with
--node, FAMILY-N.node (TetGen's own format, coordinates printed with 17 significant
digits so they read back bit-exactly). Existing files are kept.

Families:
  uniform   uniform in the unit cube
  clusters  100 Gaussian clusters, centres uniform in the cube, sigma in [0.01, 0.05]
  grid      integer grid k^3, k = round(n^(1/3)) (so 1e6 -> 100^3), lexicographic order
  sphere    normalized Gaussians: on the unit sphere up to rounding (nearly co-spherical)
  cosphere  exactly co-spherical: n of the integer points (a²+b²−c²−d², 2(bc+ad), 2(bd−ac))
            with a²+b²+c²+d² = M, all on the sphere of radius M centred at 0 (checked in
            integers), M = 3²·5·7·11·13, 3·5·7·11·13·17 or 3²·5·7·11·13·17 (the first with enough points), a seeded
            random subset
  offset    uniform in the cube + 1e6 in each coordinate
  gaussian  one standard normal distribution in 3-D
  p12       Joe's P12: k = n//2 points (cos(i a), sin(i a), 0), a = 2 pi / k, i = 1..k,
            and m = n - k points (0, 0, (i-1)/(m-1)), i = 1..m; n(n-2)/4 tetrahedra
"""

import argparse
import math
import os
import sys

import numpy as np

FAMILIES = [
    "uniform",
    "clusters",
    "grid",
    "sphere",
    "offset",
    "p12",
    "cosphere",
    "gaussian",
]


# Odd M with many representations as a sum of four squares (8·σ(M) of them), and
# the number of distinct points each gives (cosphere_points(M)).
COSPHERE_M = (45045, 255255, 765765)
COSPHERE_MAX_N = 1_000_000


def cosphere_points(m):
    """All distinct integer points R(q)·(m, 0, 0)/m for quaternions q with |q|² = m."""
    s = math.isqrt(m)
    r = np.arange(-s, s + 1, dtype=np.int64)
    b, c = np.meshgrid(r, r, indexing="ij")
    b, c = b.ravel(), c.ravel()
    out = []
    for a in range(-s, s + 1):
        d2 = m - a * a - b * b - c * c
        ok = d2 >= 0
        bb, cc, d2 = b[ok], c[ok], d2[ok]
        d = np.sqrt(d2).round().astype(np.int64)  # exact below 2^52; checked next
        sq = d * d == d2
        bb, cc, d = bb[sq], cc[sq], d[sq]
        for dd in (d, -d):
            out.append(
                np.stack(
                    [
                        a * a + bb * bb - cc * cc - dd * dd,
                        2 * (bb * cc + a * dd),
                        2 * (bb * dd - a * cc),
                    ],
                    axis=1,
                )
            )
    pts = np.unique(np.concatenate(out), axis=0)
    assert np.all((pts * pts).sum(axis=1) == m * m), "not co-spherical"
    return pts


def make(family, n, seed=12345):
    rng = np.random.default_rng([seed, FAMILIES.index(family), n])
    if family == "uniform":
        return rng.random((n, 3))
    if family == "offset":
        return rng.random((n, 3)) + 1e6
    if family == "gaussian":
        return rng.standard_normal((n, 3))
    if family == "clusters":
        c = 100
        centres = rng.random((c, 3))
        sigma = rng.uniform(0.01, 0.05, c)
        lab = rng.integers(0, c, n)
        return centres[lab] + rng.standard_normal((n, 3)) * sigma[lab, None]
    if family == "sphere":
        v = rng.standard_normal((n, 3))
        return v / np.linalg.norm(v, axis=1)[:, None]
    if family == "cosphere":
        for m in COSPHERE_M:
            pts = cosphere_points(m)
            if len(pts) >= n:
                return pts[np.sort(rng.choice(len(pts), n, replace=False))].astype(
                    np.float64
                )
        raise SystemExit(f"cosphere: at most {len(pts)} points")
    if family == "grid":
        k = int(round(n ** (1.0 / 3.0)))
        i, j, l = np.meshgrid(np.arange(k), np.arange(k), np.arange(k), indexing="ij")
        return np.stack([i.ravel(), j.ravel(), l.ravel()], axis=1).astype(np.float64)
    if family == "p12":
        k = n // 2
        m = n - k
        a = 2.0 * np.pi / k
        t = np.arange(1, k + 1) * a
        circle = np.stack([np.cos(t), np.sin(t), np.zeros(k)], axis=1)
        axis = np.zeros((m, 3))
        axis[:, 2] = np.arange(m) / (m - 1.0)
        return np.concatenate([circle, axis])
    raise SystemExit(f"unknown family {family!r}")


def actual_n(family, n):
    if family == "grid":
        return int(round(n ** (1.0 / 3.0))) ** 3
    return n


def write_bin(path, pts):
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(np.array([len(pts)], dtype="<u8").tobytes())
        f.write(np.ascontiguousarray(pts, dtype="<f8").tobytes())
    os.replace(tmp, path)


def write_node(path, pts):
    tmp = path + ".tmp"
    n = len(pts)
    with open(tmp, "w") as f:
        f.write(f"{n} 3 0 0\n")
        chunk = 200_000
        for s in range(0, n, chunk):
            block = pts[s : s + chunk]
            idx = np.arange(s + 1, s + 1 + len(block))
            f.write(
                "".join(
                    f"{i} {x!r} {y!r} {z!r}\n"
                    for i, (x, y, z) in zip(idx.tolist(), block.tolist())
                )
            )
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("family", choices=FAMILIES)
    ap.add_argument("n", type=float)
    ap.add_argument("--dir", default=os.path.join(os.path.dirname(__file__), "data"))
    ap.add_argument(
        "--node", action="store_true", help="also write the TetGen .node file"
    )
    a = ap.parse_args()
    n = int(a.n)
    os.makedirs(a.dir, exist_ok=True)
    base = os.path.join(a.dir, f"{a.family}-{n}")
    pts = None
    if not os.path.exists(base + ".bin"):
        pts = make(a.family, n)
        write_bin(base + ".bin", pts)
    if a.node and not os.path.exists(base + ".node"):
        if pts is None:
            pts = make(a.family, n)
        write_node(base + ".node", pts)
    print(base)


if __name__ == "__main__":
    sys.exit(main())
