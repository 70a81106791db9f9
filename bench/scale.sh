#!/usr/bin/env bash
# Large runs through the user-facing paths, with wall time and peak memory:
# 10^7 uniform points and the 100^3 grid, through the CLI (`tetflip triangulate`,
# TetGen output written) and through Python (`tetflip.Delaunay`). Not a test: run
# it and report (docs/benchmarks.md).
#
#   bench/scale.sh [--n 1e7] [--grid 1e6] [--out DIR]
#
# Needs the release CLI (built here) and the Python package in python/.venv
# (bash scripts/test-python.sh builds it). Inputs come from bench/gen.py (seeded).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
N=1e7 GRID=1e6 OUT="$ROOT/bench/scale-out"
while (($#)); do
  case "$1" in
    --n) N=$2; shift 2 ;;
    --grid) GRID=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    *) echo "usage: bench/scale.sh [--n 1e7] [--grid 1e6] [--out DIR]" >&2; exit 2 ;;
  esac
done
PY="$ROOT/python/.venv/bin/python"
[[ -x "$PY" ]] || { echo "scale.sh: run scripts/test-python.sh first (python/.venv)" >&2; exit 2; }
command -v /usr/bin/time >/dev/null || { echo "scale.sh: needs /usr/bin/time (apt-get install time)" >&2; exit 2; }
mkdir -p "$OUT"
cargo build --release -q -p tetflip-cli --manifest-path "$ROOT/Cargo.toml"
BIN="$ROOT/target/release/tetflip"
echo "# bench/scale.sh on $(hostname), $(nproc) cores, $(date -u +%Y-%m-%dT%H:%MZ)"
printf '| path | input | n | tetrahedra | construction s | wall s | peak RSS MB |\n|---|---|---:|---:|---:|---:|---:|\n'
for spec in "uniform $N" "grid $GRID"; do
  set -- $spec
  fam=$1 n=$2
  stem=$("$PY" "$ROOT/bench/gen.py" "$fam" "$n" --dir "$OUT" --node)
  npts=$("$PY" -c "import sys; print(int(float(sys.argv[1])))" "$n")
  # CLI: read the .node, triangulate, write .node/.ele (all or nothing).
  /usr/bin/time -f "%e %M" -o "$OUT/time.txt" "$BIN" triangulate "$stem.node" -o "$OUT/cli-$fam.ele" --stats >"$OUT/stats.json"
  read -r wall rss <"$OUT/time.txt"
  tets=$(sed -n 's/.*"ntet": \([0-9]*\).*/\1/p' "$OUT/stats.json")
  tim=$(sed -n 's/.*"tim": \([0-9.e-]*\).*/\1/p' "$OUT/stats.json")
  printf '| CLI | %s | %s | %s | %.2f | %.2f | %d |\n' "$fam" "$npts" "$tets" "$tim" "$wall" "$((rss / 1024))"
  rm -f "$OUT/cli-$fam.ele" "$OUT/cli-$fam.node"
  # Python: the .bin as a NumPy array, tetflip.Delaunay.
  /usr/bin/time -f "%e %M" -o "$OUT/time.txt" "$PY" - "$stem.bin" >"$OUT/py.txt" <<'EOF'
import sys, time
import numpy as np
import tetflip
with open(sys.argv[1], "rb") as f:
    n = int(np.frombuffer(f.read(8), "<u8")[0])
    pts = np.frombuffer(f.read(), "<f8").reshape(n, 3)
t0 = time.perf_counter()
tri = tetflip.Delaunay(pts)
print(tri.nsimplex, time.perf_counter() - t0)
EOF
  read -r wall rss <"$OUT/time.txt"
  read -r tets tim <"$OUT/py.txt"
  printf '| Python | %s | %s | %s | %.2f | %.2f | %d |\n' "$fam" "$npts" "$tets" "$tim" "$wall" "$((rss / 1024))"
done
