"""scipy peer: scipy.spatial.Delaunay (Qhull). Prints {"seconds": constructor only, "tets": simplices}."""

import json
import sys
import time

import numpy as np
from scipy.spatial import Delaunay


def main():
    path = sys.argv[1]
    with open(path, "rb") as f:
        n = int(np.frombuffer(f.read(8), dtype="<u8")[0])
        pts = np.frombuffer(f.read(24 * n), dtype="<f8").reshape(n, 3).copy()
    t0 = time.perf_counter()
    tri = Delaunay(pts)
    s = time.perf_counter() - t0
    print(
        json.dumps({"seconds": round(s, 6), "tets": int(len(tri.simplices))}),
        flush=True,
    )


if __name__ == "__main__":
    main()
