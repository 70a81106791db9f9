#!/usr/bin/env bash
# A/B timing of two bench_driver builds on the same point files, runs alternating
# (A B A B ...) so that drifts of the machine hit both alike; prints per file the
# median seconds of each, their ratio B/A, and whether the outputs agree (tetrahedra
# count and canonical checksum).
#
#   bench/ab.sh A_DRIVER B_DRIVER [--repeat 5] FILE.bin...
#
# Build a driver with `cargo build --release -p tetflip-core --example bench_driver`
# (target/release/examples/bench_driver), e.g. once in a worktree of the old commit.
set -euo pipefail
A=$1 B=$2; shift 2
R=5
if [[ ${1:-} == --repeat ]]; then R=$2; shift 2; fi
med() { sort -g | awk '{v[NR]=$1} END {print (NR%2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'; }
field() { sed -n "s/.*\"$1\": \"\{0,1\}\([^,\"}]*\).*/\1/p"; }
printf '%-28s %10s %10s %7s  %s\n' file A_s B_s B/A same-output
for f in "$@"; do
  ta=() tb=()
  for ((i = 0; i < R; i++)); do
    la=$("$A" "$f" --checksum); lb=$("$B" "$f" --checksum)
    ta+=("$(field seconds <<<"$la")"); tb+=("$(field seconds <<<"$lb")")
  done
  ma=$(printf '%s\n' "${ta[@]}" | med); mb=$(printf '%s\n' "${tb[@]}" | med)
  same=no
  [[ "$(field tets <<<"$la") $(field checksum <<<"$la")" == "$(field tets <<<"$lb") $(field checksum <<<"$lb")" ]] && same=yes
  printf '%-28s %10.3f %10.3f %7.3f  %s\n' "$(basename "$f")" "$ma" "$mb" "$(awk -v a="$ma" -v b="$mb" 'BEGIN{print b/a}')" "$same"
done
