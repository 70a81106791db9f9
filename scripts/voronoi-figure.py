"""The user guide's Voronoi picture (docs/images/voronoi-slice.svg): cells of a grid
beside random points in one box, cut by the plane z = 0.4, coloured by volume.

    python scripts/voronoi-figure.py [OUT.svg]
"""

import sys

import numpy as np

import tetflip


def colour(t):
    """A viridis-like ramp, t in [0, 1]."""
    stops = [(68, 1, 84), (59, 82, 139), (33, 145, 140), (94, 201, 98), (253, 231, 37)]
    t = min(max(t, 0.0), 1.0) * (len(stops) - 1)
    i = min(int(t), len(stops) - 2)
    f = t - i
    c = [round(a + (b - a) * f) for a, b in zip(stops[i], stops[i + 1])]
    return "#%02x%02x%02x" % tuple(c)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "docs/images/voronoi-slice.svg"
    g = (np.arange(4) + 0.5) / 4
    grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    rng = np.random.default_rng(7)
    rand = rng.random((150, 3)) + [1, 0, 0]
    pts = np.vstack([grid, rand])
    cells = tetflip.voronoi_cells(pts, [0, 0, 0, 2, 1, 1])
    z, scale, pad = 0.4, 400, 10
    lo, hi = np.log(cells.volumes.min()), np.log(cells.volumes.max())
    shapes = []
    for i in range(len(pts)):
        v = cells.cell_points(i)
        hits = []
        for face in cells.faces(i):
            for a, b in zip(face, np.roll(face, -1)):
                za, zb = v[a][2] - z, v[b][2] - z
                if za * zb < 0:
                    t = za / (za - zb)
                    hits.append(v[a] + t * (v[b] - v[a]))
        if len(hits) < 3:
            continue
        # Each edge is in two faces: keep one of each crossing.
        h = np.unique(np.round(np.array(hits)[:, :2], 12), axis=0)
        c = h.mean(axis=0)
        h = h[np.argsort(np.arctan2(h[:, 1] - c[1], h[:, 0] - c[0]))]
        path = " ".join(f"{pad + x * scale:.2f},{pad + (1 - y) * scale:.2f}" for x, y in h)
        fill = colour((np.log(cells.volumes[i]) - lo) / (hi - lo))
        shapes.append(f'<polygon points="{path}" fill="{fill}" stroke="white" stroke-width="1"/>')
    w, hgt = 2 * scale + 2 * pad, scale + 2 * pad
    with open(out, "w") as f:
        f.write(f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{hgt}" viewBox="0 0 {w} {hgt}">\n')
        f.write("\n".join(shapes))
        f.write("\n</svg>\n")
    print(f"{out}: {len(shapes)} cells cut by z = {z}; box volume {cells.volumes.sum():.15f}")


if __name__ == "__main__":
    main()
