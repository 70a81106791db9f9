"""Time reading a mesh file back (bench/io.sh): numpy for .npz, meshio otherwise."""

import sys
import time

import numpy as np

t = time.perf_counter()
p = sys.argv[1]
if p.endswith(".npz"):
    with np.load(p) as z:
        _ = [z[k] for k in z.files]
else:
    import meshio

    meshio.read(p)
print(f"READ {time.perf_counter() - t:.2f}")
