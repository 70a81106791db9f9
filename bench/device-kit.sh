#!/usr/bin/env bash
# The thread-scaling curve on the device machine (16 cores; no network there):
# tetflip with 1, 2, 4, 8, 16 threads beside Geogram's (PDEL) and CGAL's
# (Parallel_tag, TBB) parallel modes, at 10^6 and 10^7 uniform points.
#
#   bench/device-kit.sh pack     # here: build the drivers and gather them, the
#                                # shared libraries they need and GNU time into
#                                # bench/build/device-kit (about 30 MB)
#   bench/device-kit.sh run      # there, from the repository root (the device
#                                # tool's `carry: ["bench/build/device-kit"]`):
#                                # JSON lines and a Markdown table into $OUT
#
# Environment for `run`: SIZES (default "1000000 10000000"), THREADS (default
# "1 2 4 8 16"), REPEAT (default 3 at 10^6, 1 above), TOOLS (default "tetflip
# tetflip-pull geogram cgal"; tetflip-pull: pulled ties, one region per
# thread), LIMIT (seconds a run, default 120). tetflip's lines carry its
# phase times (bench_driver --phases). tetflip runs first at
# every size, so that a run cut short still has its curve. Points come from the
# kit's gen_points (seeded; not bench/gen.py's generator, which needs numpy).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
KIT="$ROOT/bench/build/device-kit"
case "${1:-}" in
pack)
  BENCH_SETUP_ONLY=1 bash "$ROOT/bench/run.sh"
  (cd "$ROOT" && cargo build --release -q -p tetflip-core --example gen_points)
  rm -rf "$KIT" && mkdir -p "$KIT/lib"
  B="$ROOT/bench/build"
  cp "$B/tetflip_driver" "$B/geogram_driver" "$B/cgal_driver" "$B/cgal_par_driver" "$KIT/"
  cp "${CARGO_TARGET_DIR:-$ROOT/target}/release/examples/gen_points" "$KIT/"
  cp /usr/bin/time "$KIT/gnu-time"
  strip "$KIT"/*_driver "$KIT"/gen_points 2>/dev/null || true
  # Every shared library the drivers load, except the C library's own.
  for d in "$KIT"/*_driver "$KIT/gnu-time"; do
    ldd "$d" | awk '/=> \//{print $3}'
  done | sort -u | grep -Ev '/(libc|libm|libdl|libpthread|librt|ld-linux[^/]*)\.so' | while read -r lib; do
    cp -L "$lib" "$KIT/lib/"
  done
  du -sh "$KIT"
  ;;
run)
  [[ -x "$KIT/tetflip_driver" ]] || { echo "device-kit.sh: no kit at $KIT (run 'pack' here, carry it)" >&2; exit 2; }
  export LD_LIBRARY_PATH="$KIT/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  OUT="${OUT:-$ROOT/bench/results}"
  mkdir -p "$OUT"
  SIZES="${SIZES:-1000000 10000000}"
  THREADS="${THREADS:-1 2 4 8 16}"
  TOOLS="${TOOLS:-tetflip tetflip-pull geogram cgal}"
  LIMIT="${LIMIT:-120}"
  LOG="$OUT/device-scaling.jsonl"
  : >"$LOG"
  echo "# $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(date -u +%Y-%m-%dT%H:%MZ)" | tee "$OUT/device-scaling.md"
  TMP="${TMPDIR:-/tmp}"
  for n in $SIZES; do
    pts="$TMP/uniform-$n.bin"
    [[ -s "$pts" ]] || "$KIT/gen_points" "$n" 1 "$pts"
    rep="${REPEAT:-$([[ $n -le 1000000 ]] && echo 3 || echo 1)}"
    for tool in $TOOLS; do
      for t in $THREADS; do
        case "$tool" in
        tetflip) cmd=("$KIT/tetflip_driver" "$pts" --threads "$t" --phases) ;;
        tetflip-pull) cmd=("$KIT/tetflip_driver" "$pts" --threads "$t" --ties pull --phases) ;;
        geogram) cmd=("$KIT/geogram_driver" "$pts" "$t") ;;
        cgal) if ((t == 1)); then cmd=("$KIT/cgal_driver" "$pts"); else cmd=("$KIT/cgal_par_driver" "$pts" "$t"); fi ;;
        esac
        for ((i = 0; i < rep; i++)); do
          # The driver's JSON line (Geogram prints its log on stdout too).
          if line=$(timeout "$LIMIT" "$KIT/gnu-time" -f '%M' -o "$TMP/rss" "${cmd[@]}" 2>"$TMP/err" | grep '^{' | tail -1); then
            echo "{\"tool\": \"$tool\", \"n\": $n, \"threads\": $t, \"peak_kb\": $(tail -1 "$TMP/rss"), \"run\": $line}" | tee -a "$LOG"
          else
            echo "{\"tool\": \"$tool\", \"n\": $n, \"threads\": $t, \"failed\": \"$(tail -c 200 "$TMP/err" | tr '"\n' "' ")\"}" | tee -a "$LOG"
          fi
        done
      done
    done
  done
  # Medians, and the speed-up over each tool's own single thread.
  {
    echo "| n | tool | threads | median s | speed-up | peak MB |"
    echo "|---:|---|---:|---:|---:|---:|"
    sed -n 's/.*"tool": "\([a-z-]*\)", "n": \([0-9]*\), "threads": \([0-9]*\), "peak_kb": \([0-9]*\), "run": {"seconds": \([0-9.]*\).*/\2 \1 \3 \5 \4/p' "$LOG" |
      sort -k1,1n -k2,2 -k3,3n -k4,4g |
      awk '{k=$1" "$2" "$3; s[k]=s[k]" "$4; m[k]=$5; if (!(k in seen)) {seen[k]=1; order[++c]=k}}
           END {for (i=1;i<=c;i++) {k=order[i]; split(substr(s[k],2),v," "); med=v[int((length(v)+1)/2)];
                split(k,f," "); if (f[3]==1) base[f[1]" "f[2]]=med;
                b=base[f[1]" "f[2]]; printf "| %s | %s | %s | %.3f | %s | %.0f |\n", f[1], f[2], f[3], med, (b?sprintf("%.2f", b/med):"-"), m[k]/1024}}'
  } | tee -a "$OUT/device-scaling.md"
  ;;
*)
  sed -n '2,17p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
  exit 2
  ;;
esac
