#!/usr/bin/env bash
# Every check the project promises: Rust format, lints and tests; Python lint, the stub
# check of the compiled module, and the test suite (against the installed package).
set -euo pipefail
cd "$(dirname "$0")/.."

# Format and lints run with the pinned toolchain (the workspace's rust-version), so a new
# stable rustfmt or clippy cannot turn this script red. No rust-toolchain.toml: a plain
# `pip install .` builds with whatever toolchain the user has.
RUST_PIN=1.95.0
if ! command -v rustup >/dev/null 2>&1 \
    || ! cargo +"$RUST_PIN" fmt --version >/dev/null 2>&1 \
    || ! cargo +"$RUST_PIN" clippy --version >/dev/null 2>&1; then
    echo "scripts/test.sh needs rustup's Rust $RUST_PIN with rustfmt and clippy: rustup toolchain install $RUST_PIN --component rustfmt clippy" >&2
    exit 1
fi

echo "== cargo fmt --check (Rust $RUST_PIN)"
cargo +"$RUST_PIN" fmt --all --check
echo "== cargo clippy (Rust $RUST_PIN, warnings are errors)"
cargo +"$RUST_PIN" clippy --workspace --all-targets -- -D warnings
echo "== cargo test"
cargo test
echo "== ruff"
python -m ruff check python tests benches
python -m ruff format --check python tests benches
echo "== mypy and stubtest"
python -m mypy
python -m mypy.stubtest slung._core
echo "== pytest"
python -m pytest -q
