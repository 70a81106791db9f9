#!/usr/bin/env bash
# Build and run every test of the project (the README's test command): format and
# lints on every Rust project (the workspace, python/, fuzz/) and on the Python code,
# the docs with warnings denied, the declared MSRV, then the tests.
set -euo pipefail
cd "$(dirname "$0")/.."
MANIFESTS=(Cargo.toml python/Cargo.toml fuzz/Cargo.toml)

if cargo fmt --version >/dev/null 2>&1; then
  for m in "${MANIFESTS[@]}"; do cargo fmt --manifest-path "$m" --all -- --check; done
else
  echo "test.sh: rustfmt missing, format check skipped" >&2
fi
if cargo clippy --version >/dev/null 2>&1; then
  cargo clippy --workspace --all-targets --locked -- -D warnings
  # Separate target dirs, as the Python build and the fuzz build use.
  CARGO_TARGET_DIR="$PWD/python/target" cargo clippy --manifest-path python/Cargo.toml --all-targets --locked -- -D warnings
  # Builds the fuzz target too (as a plain binary; `cargo +nightly fuzz run` instruments it).
  # libfuzzer-sys compiles libFuzzer, which needs a C++ compiler.
  if command -v c++ >/dev/null 2>&1; then
    CARGO_TARGET_DIR="$PWD/fuzz/target" cargo clippy --manifest-path fuzz/Cargo.toml --all-targets --locked -- -D warnings
  else
    echo "test.sh: no C++ compiler, fuzz target not built" >&2
  fi
else
  echo "test.sh: clippy missing, lint skipped" >&2
fi
# The API docs: broken links and missing docs are errors.
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked --quiet
# The declared minimum supported Rust version (Cargo.toml rust-version) builds.
MSRV=$(sed -n 's/^rust-version = "\(.*\)"/\1/p' Cargo.toml)
if command -v rustup >/dev/null 2>&1 && { rustup run "$MSRV" rustc --version >/dev/null 2>&1 \
    || rustup toolchain install "$MSRV" --profile minimal >/dev/null 2>&1; }; then
  cargo "+$MSRV" check --workspace --locked --quiet --target-dir target/msrv
else
  echo "test.sh: toolchain $MSRV (MSRV) unavailable, MSRV check skipped" >&2
fi
cargo test --workspace --locked
# A short libFuzzer run of every fuzz target (stable toolchain; libFuzzer needs C++).
if command -v c++ >/dev/null 2>&1; then
  FUZZ_SECONDS="${FUZZ_SECONDS:-10}" bash scripts/fuzz-smoke.sh
else
  echo "test.sh: no C++ compiler, fuzz smoke run skipped" >&2
fi
# The Python package (PyO3 + maturin): builds it in python/.venv, lints it (ruff) and runs pytest.
bash scripts/test-python.sh
