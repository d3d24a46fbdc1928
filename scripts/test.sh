#!/usr/bin/env bash
# Runs all of HPL's tests: formatting, lints, and every crate's unit, property, golden and CLI tests.
# This is the one test command; .ci/run calls it. Rust (cargo, rustfmt, clippy) is all it needs.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets --quiet -- -D warnings
echo "== cargo test"
cargo test --workspace
