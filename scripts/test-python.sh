#!/usr/bin/env bash
# Build the Python package (python/) and run its tests.
# Needs only Python >= 3.9 with pip and Rust; creates (or reuses) python/.venv.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
VENV="python/.venv"
if [ ! -x "$VENV/bin/python" ]; then
  "$PY" -m venv "$VENV"
fi
VPY="$VENV/bin/python"
export PATH="$PWD/$VENV/bin:$PATH"   # the maturin backend runs `maturin` from PATH
"$VPY" -m pip install -q --disable-pip-version-check \
  "maturin==1.16.0" "numpy==2.4.6" "scipy==1.17.1" "pytest==9.0.3" "meshio==5.3.5" "ruff==0.17.5" \
  "dask[distributed]==2026.8.0" "pyarrow==26.0.1" "pyvoro-mmalahe==1.3.4" \
  "freud-analysis==3.4.0"
# VTK's and Gmsh's own readers check the .vtu/.vtk and .msh/.mesh output too
# (python/tests/test_formats.py) when their wheels are installed; vtk's is 140 MB, so
# only on request: TETFLIP_TEST_READERS=1 (with pyvista, for VoronoiCells.to_pyvista).
if [ "${TETFLIP_TEST_READERS:-0}" = 1 ]; then
  "$VPY" -m pip install -q --disable-pip-version-check "vtk==9.7.2" "gmsh==4.15.2" "pyvista==0.49.1"
fi
# Lint the Python code (python/pyproject.toml [tool.ruff]).
"$VENV/bin/ruff" check python
"$VENV/bin/ruff" format --check python
# Separate target dir: does not wait on the workspace's build lock.
export CARGO_TARGET_DIR="$PWD/python/target"
"$VPY" -m pip install -q --disable-pip-version-check --no-build-isolation --force-reinstall --no-deps ./python

# Run from the repository root so that python/tetflip (the sources, without the
# built extension) does not shadow the installed package.
exec "$VENV/bin/pytest" python/tests -q
