#!/usr/bin/env bash
# Construction benchmark of tetflip against CGAL, Geogram, TetGen and scipy.
#
#   bench/run.sh [--quick] [--sizes 1e5,1e6,4e6] [--families uniform,clusters,...]
#                [--repeat 3] [--peers cgal,geogram,tetgen,scipy] [--out docs/benchmarks.md]
#                [--timeout 600] [--scipy-max-n 1e6] [--scipy-large-repeat 1] [--verify]
#
# One-time setup (skipped when already done):
#   - Debian packages: libcgal-dev libtbb-dev tetgen libgmp-dev libmpfr-dev time (apt-get; needs root or sudo)
#   - bench/.venv with geogram==0.0.7 (its wheel ships lib64/libgeogram.a and
#     include/geogram1/), scipy, numpy
#   - drivers built into bench/build/ (rebuilt when their sources change)
# Then bench/harness.py generates the inputs into bench/data/, runs every tool on the
# same files in a rotating order, prints the table and writes it between the
# <!-- bench:begin --> / <!-- bench:end --> markers of --out (text outside is kept).
# Raw per-run records go to bench/results/.
set -euo pipefail

BENCH="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(dirname "$BENCH")"
BUILD="$BENCH/build"
VENV="$BENCH/.venv"
CMDLINE="bench/run.sh$(printf ' %q' "$@")"
log() { echo "[bench] $*" >&2; }

for a in "$@"; do
  case "$a" in
    -h|--help)
      if [[ -x "$BENCH/.venv/bin/python" ]]; then exec "$BENCH/.venv/bin/python" "$BENCH/harness.py" --help; fi
      sed -n '2,17p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
  esac
done

# --- Debian packages -------------------------------------------------------------
PKGS=(libcgal-dev libtbb-dev tetgen libgmp-dev libmpfr-dev time g++)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [[ $(id -u) -eq 0 ]] || SUDO="sudo"
  log "installing Debian packages: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >&2
fi

# --- Python venv: geogram (static lib + headers), scipy, numpy -------------------
PY="$VENV/bin/python"
if ! "$PY" -c "import scipy, numpy, importlib.metadata as m; assert m.version('geogram') == '0.0.7'" 2>/dev/null; then
  log "creating $VENV (geogram==0.0.7, scipy, numpy)"
  python3 -m venv "$VENV"
  "$PY" -m pip install -q --upgrade pip >&2
  "$PY" -m pip install -q geogram==0.0.7 scipy numpy >&2
fi
# The wheel installs lib64/ and include/ into site-packages (or the venv's data dir).
GEO_LIB=$(find "$VENV" -path '*lib64/libgeogram.a' -print -quit)
GEO_INC=$(find "$VENV" -type d -path '*include/geogram1' -print -quit)
GEO_LIBS_DIR=$(find "$VENV" -type d -name 'geogram.libs' -print -quit)
GEO_TBB=$(find "$GEO_LIBS_DIR" -name 'libtbb*.so*' -print -quit 2>/dev/null || true)
[[ -n "$GEO_LIB" && -n "$GEO_INC" ]] || { log "libgeogram.a or include/geogram1 not found in $VENV"; exit 1; }

# --- drivers ---------------------------------------------------------------------
mkdir -p "$BUILD"
stale() {  # stale OUT SRC...: OUT missing or older than a SRC
  local out=$1; shift
  [[ -x "$out" ]] || return 0
  local s; for s in "$@"; do [[ "$s" -nt "$out" ]] && return 0; done
  return 1
}
D="$BENCH/drivers"
if stale "$BUILD/cgal_driver" "$D/cgal_driver.cpp" "$D/points_io.h"; then
  log "building cgal_driver"
  g++ -std=c++17 -O3 -DNDEBUG -o "$BUILD/cgal_driver" "$D/cgal_driver.cpp" -lgmp -lmpfr
fi
if stale "$BUILD/geogram_driver" "$D/geogram_driver.cpp" "$D/points_io.h"; then
  log "building geogram_driver"
  # libgeogram.a uses OpenMP (GOMP_*) and, through parallel STL, the TBB 2020 ABI
  # (libtbb.so.2, which the wheel ships in geogram.libs/; Debian's oneTBB is .so.12).
  g++ -std=c++17 -O3 -DNDEBUG -I"$GEO_INC" -o "$BUILD/geogram_driver" "$D/geogram_driver.cpp" \
    "$GEO_LIB" ${GEO_TBB:+"$GEO_TBB" -Wl,-rpath,"$GEO_LIBS_DIR"} -fopenmp -lpthread -ldl
fi
if stale "$BUILD/cgal_par_driver" "$D/cgal_par_driver.cpp" "$D/points_io.h"; then
  log "building cgal_par_driver (CGAL's parallel mode, TBB)"
  g++ -std=c++17 -O3 -DNDEBUG -DCGAL_LINKED_WITH_TBB -o "$BUILD/cgal_par_driver" "$D/cgal_par_driver.cpp" \
    -ltbb -ltbbmalloc -lgmp -lmpfr -lpthread
fi
log "building tetflip bench_driver (cargo --release)"
(cd "$ROOT" && cargo build --release -q -p tetflip-core --example bench_driver >&2)
TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
cp -f "$TARGET_DIR/release/examples/bench_driver" "$BUILD/tetflip_driver"

# --- run -------------------------------------------------------------------------
cd "$ROOT"
[[ "${BENCH_SETUP_ONLY:-}" ]] && exit 0
exec "$PY" "$BENCH/harness.py" --command "$CMDLINE" "$@"
