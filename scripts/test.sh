#!/usr/bin/env bash
# Build and run every test of the project (the README's test command).
set -euo pipefail
cd "$(dirname "$0")/.."
if cargo fmt --version >/dev/null 2>&1; then cargo fmt --all -- --check; else echo "test.sh: rustfmt missing, format check skipped" >&2; fi
if cargo clippy --version >/dev/null 2>&1; then cargo clippy --workspace --all-targets --locked -- -D warnings; else echo "test.sh: clippy missing, lint skipped" >&2; fi
cargo test --workspace --locked
# The Python package (PyO3 + maturin): builds it in python/.venv and runs pytest.
bash scripts/test-python.sh
