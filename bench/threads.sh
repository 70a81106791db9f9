#!/usr/bin/env bash
# Thread benchmark: tetflip with 1 and N threads beside Geogram's (PDEL) and
# CGAL's (Parallel_tag, TBB) parallel modes; medians of --repeat runs.
#
#   bench/threads.sh [--families uniform,gaussian] [--n 1e6] [--threads 1,2] [--repeat 5]
#
# Sets up and builds like bench/run.sh (which it runs with BENCH_SETUP_ONLY=1),
# then runs bench/threads.py. Use a quiet machine.
set -euo pipefail
BENCH="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
BENCH_SETUP_ONLY=1 bash "$BENCH/run.sh"
exec "$BENCH/.venv/bin/python" "$BENCH/threads.py" "$@"
