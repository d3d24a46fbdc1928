#!/usr/bin/env bash
# Runs all of HPL's tests: formatting, lints, the docs' links, and every crate's unit, property,
# golden (tests/golden/) and CLI tests. This is the one test command; .ci/run calls it. Rust
# (cargo, rustfmt, clippy, rustdoc) is all the first four steps need; the last one installs the
# Aseba playground (Debian packages, as root) and runs the playground tests of the robot crates
# and of the CLI in a private network namespace (scripts/sim/).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets --quiet -- -D warnings
echo "== cargo doc (broken links and other rustdoc warnings fail)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet
echo "== cargo test"
cargo test --workspace
echo "== simulator tests (Aseba playground in a private network namespace)"
bash scripts/sim/install.sh
bash scripts/sim/run-tests.sh
