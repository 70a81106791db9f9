#!/usr/bin/env bash
# Writing time of each binary mesh format against the construction time.
#
# Usage: bench/io.sh [N] [DIR]     (default N = 1e7, DIR = /tmp/tetflip-io)
#
# Generates N uniform points (bench/gen.py, seeded; TetGen .node), then runs
# `tetflip triangulate --stats` once per format and encoding (release build) and
# reports from its --stats: the input read seconds, the construction seconds (tim),
# the cell-data seconds (volume, min_solid_angle, radius_ratio on every core) and
# the write seconds (all-or-nothing: temporary file, fsync, rename), the file size,
# and write / construction. With READ=1 it also times reading each file back with
# numpy (.npz) or meshio (the others) in python/.venv (bench/io_read.py). Each output is removed after
# its run (10^7 points make 1.4-2.4 GB files).
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-1e7}
DIR=${2:-/tmp/tetflip-io}
PY=${PYTHON:-python/.venv/bin/python}
mkdir -p "$DIR"
cargo build --release --locked -q -p tetflip-cli
BIN=target/release/tetflip
"$PY" bench/gen.py uniform "$N" --dir "$DIR" --node >/dev/null
NAME=$("$PY" -c "print(f'uniform-{int(float(\"$N\"))}')")
IN="$DIR/$NAME.node"
echo "# tetflip I/O benchmark: $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores, $(git rev-parse --short HEAD), load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# input: $IN ($(du -h "$IN" | cut -f1))"
printf '| format | encoding | read input s | construction s | cell data s | write s | MB | write/construction | (cell data+write)/construction | read back s |\n'
printf '|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n'
# FORMAT:ENCODING[:nocd] (nocd: --no-cell-data, the mesh alone)
for case in ${CASES:-vtu:binary vtu:binary:nocd vtu:zlib vtk:binary msh:binary npz:binary}; do
  IFS=: read -r ext enc nocd <<<"$case"
  out="$DIR/out.$ext"
  json=$("$BIN" triangulate "$IN" -o "$out" --encoding "$enc" --stats ${nocd:+--no-cell-data})
  size=$(stat -c %s "$out")
  back="-"
  if [ "${READ:-0}" = 1 ]; then
    back=$(timeout 900 "$PY" bench/io_read.py "$out" 2>/dev/null | sed -n 's/^READ //p' || true)
    back=${back:-"> 900 or failed"}
  fi
  "$PY" - "$ext" "$enc${nocd:+, no cell data}" "$size" "$back" <<EOF
import json, sys
s = json.loads('''$json''')
ext, enc, size, back = sys.argv[1:]
tim, cd, wr = s["tim"], s["cell_data_seconds"], s["write_seconds"]
print(f"| .{ext} | {enc} | {s['read_seconds']:.2f} | {tim:.2f} | {cd:.2f} | {wr:.2f} | {int(size) / 1e6:.0f} | {wr / tim:.1%} | {(cd + wr) / tim:.1%} | {back} |")
EOF
  rm -f "$out"
done
