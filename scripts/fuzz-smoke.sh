#!/usr/bin/env bash
# A short libFuzzer run of every fuzz target (fuzz/fuzz_targets), as CI's fuzzing step.
# Built on the stable toolchain with the coverage instrumentation cargo-fuzz passes
# (SanitizerCoverage, no sanitizer; debug assertions and overflow checks on), so CI
# needs neither nightly nor cargo-fuzz. Each target runs FUZZ_SECONDS (default 10) from
# fuzz/seeds/TARGET (or an empty corpus) with seed FUZZ_SEED (default 1); a crash fails the script and leaves its input in fuzz/artifacts/.
# Hunting: FUZZ_SEED=0 FUZZ_SECONDS=600 FUZZ_TARGETS="parse_points triangulate" bash scripts/fuzz-smoke.sh
# Long runs: `cargo +nightly fuzz run -O TARGET -- -max_total_time=N` (fuzz/Cargo.toml).
set -euo pipefail
cd "$(dirname "$0")/.."
each=${FUZZ_SECONDS:-10}
# A fixed seed makes CI's run the same search every time (a new crash then comes from a
# change, not from luck); FUZZ_SEED=0 lets libFuzzer pick one, for hunting runs.
seed=${FUZZ_SEED:-1}
export CARGO_TARGET_DIR="$PWD/fuzz/target/smoke"
export RUSTFLAGS="--cfg fuzzing -Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares -Cdebug-assertions -Coverflow-checks"
# An explicit --target keeps RUSTFLAGS off the build scripts (as cargo-fuzz does).
host=$(rustc -vV | sed -n 's/^host: //p')
cargo build --release --locked --quiet --manifest-path fuzz/Cargo.toml --bins --target "$host"
mkdir -p fuzz/artifacts
# FUZZ_TARGETS (space-separated) picks some, for hunting runs.
for t in ${FUZZ_TARGETS:-triangulate voronoi_cells parse_plain parse_node parse_ele parse_vtu parse_points}; do
  corpus=$(mktemp -d)
  # Hand-made valid inputs (fuzz/seeds/TARGET), where there are any, start the search.
  if [ -d "fuzz/seeds/$t" ]; then cp fuzz/seeds/"$t"/* "$corpus"/; fi
  mkdir -p "fuzz/artifacts/$t"
  out=$("$CARGO_TARGET_DIR/$host/release/$t" -seed="$seed" -max_total_time="$each" -rss_limit_mb=2048 -print_final_stats=1 \
        -artifact_prefix="fuzz/artifacts/$t/" "$corpus" 2>&1) || { echo "$out" | tail -40; echo "fuzz-smoke: $t crashed" >&2; exit 1; }
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' <<<"$out")
  echo "fuzz-smoke: $t: $runs executions in ${each}s, no crash"
  rm -rf "$corpus"
done
