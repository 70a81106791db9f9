#!/usr/bin/env bash
# A/B timing of two bench_driver builds on the same point files, runs alternating
# (A B A B ...) so that drifts of the machine hit both alike; prints per file the
# minimum and median seconds of each (the minimum is the figure least touched by
# interference on a shared machine), the ratio of the minima B/A, and whether the outputs agree (tetrahedra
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
mn() { sort -g | head -1; }
med() { sort -g | awk '{v[NR]=$1} END {print (NR%2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'; }
field() { sed -n "s/.*\"$1\": \"\{0,1\}\([^,\"}]*\).*/\1/p"; }
printf '%-24s %9s %9s %9s %9s %7s  %s\n' file A_min B_min A_median B_median B/A same-output
for f in "$@"; do
  ta=() tb=()
  for ((i = 0; i < R; i++)); do
    la=$("$A" "$f" --checksum); lb=$("$B" "$f" --checksum)
    ta+=("$(field seconds <<<"$la")"); tb+=("$(field seconds <<<"$lb")")
  done
  ma=$(printf '%s\n' "${ta[@]}" | mn); mb=$(printf '%s\n' "${tb[@]}" | mn)
  da=$(printf '%s\n' "${ta[@]}" | med); db=$(printf '%s\n' "${tb[@]}" | med)
  same=no
  [[ "$(field tets <<<"$la") $(field checksum <<<"$la")" == "$(field tets <<<"$lb") $(field checksum <<<"$lb")" ]] && same=yes
  printf '%-24s %9.3f %9.3f %9.3f %9.3f %7.3f  %s\n' "$(basename "$f" .bin)" "$ma" "$mb" "$da" "$db" "$(awk -v a="$ma" -v b="$mb" 'BEGIN{print b/a}')" "$same"
done
