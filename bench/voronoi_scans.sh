#!/usr/bin/env bash
# Periodic Voronoi cells of the real scans in ../shared/realdata/orig, one thread, three
# runs each, for one or more tetflip binaries given as arguments (interleaved; default:
# target/release/tetflip). The box of each scan is its points' bounding box grown by 1 %
# a side (points on an upper periodic side are refused, so the bounding box itself will
# not do). Prints the "voronoi cells" stage times (seconds) per binary.
#   bash bench/voronoi_scans.sh /tmp/tetflip-before target/release/tetflip
set -euo pipefail
cd "$(dirname "$0")/.."
data=../shared/realdata/orig
bins=("$@")
[ ${#bins[@]} -gt 0 ] || bins=(target/release/tetflip)
declare -A box=(
  [rops_cloud.pcd]="-0.4281001 -0.2452305 -1.406124 0.41443009999999997 0.2536005 -1.005876"
  [bunny_vn.ply]="-1.02 -1.00698684 -0.7887802799999999 1.02 1.00698684 0.7887802799999999"
  [kitten.xyz]="-0.33182103 -0.50971731 -0.30151564999999997 0.33220203 0.5088863100000001 0.30086065"
  [lamppost.pcd]="-11.1859375 -0.3846875 -5.5071479705 -9.7515625 0.6034375 0.5261490205"
)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for f in rops_cloud.pcd bunny_vn.ply kitten.xyz lamppost.pcd; do
  for b in "${bins[@]}"; do
    ts=""
    for _ in 1 2 3; do
      # shellcheck disable=SC2086
      t=$("$b" voronoi "$data/$f" -o "$out/o.vtu" -v -j 1 --box ${box[$f]} --periodic xyz 2>&1 \
        | sed -n 's/.*voronoi cells: .* in \([0-9.]*\) s$/\1/p')
      ts="$ts $t"
    done
    echo "$f $b$ts"
  done
done
