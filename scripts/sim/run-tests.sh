#!/usr/bin/env bash
# Runs the simulator tests of hpl-robot (crates/robot/tests/sim*.rs) and of the hpl command
# (crates/cli/tests/sim_cli.rs) against a real, headless
# Aseba playground. The playground listens on 0.0.0.0, so the tests run inside private network
# and PID namespaces: only the loopback exists there, and every process started inside is
# killed when the run ends (unshare --kill-child, PID namespace), whatever happens.
#
# The tests are built first, outside the namespace (cargo may need crates.io), then run inside
# with --offline. Needs the tools that scripts/sim/install.sh installs, and root (or
# unprivileged user namespaces). Honours CARGO_TARGET_DIR and extra cargo test arguments after
# `--`, e.g. `scripts/sim/run-tests.sh -- dropping`.
set -euo pipefail
cd "$(dirname "$0")/../.."

for tool in asebaplayground asebaswitch dbus-daemon gdbus unshare ip timeout; do
  command -v "$tool" >/dev/null || {
    echo "run-tests.sh: $tool is missing: run scripts/sim/install.sh" >&2
    exit 1
  }
done

echo "== building the simulator tests"
cargo test -p hpl-robot --test sim --test sim_runs --test sim_aesl --test sim_calibrate --no-run
cargo test -p hpl-cli --test sim_cli --no-run

# Root can make namespaces directly; others need a user namespace that maps them to root.
userns=()
[ "$(id -u)" = 0 ] || userns=(--map-root-user)

[ "${1:-}" = "--" ] && shift
filter=""
[ $# -eq 0 ] || filter=$(printf '%q ' "$@")

echo "== running the simulator tests in a private network namespace"
timeout 600 unshare "${userns[@]}" --net --pid --fork --kill-child --mount-proc \
  bash -c "set -euo pipefail
    ip link set lo up
    HPL_SIM=1 cargo test --offline -p hpl-robot --test sim --test sim_runs --test sim_aesl --test sim_calibrate -- --ignored --test-threads=1 --nocapture $filter
    HPL_SIM=1 cargo test --offline -p hpl-cli --test sim_cli -- --ignored --test-threads=1 --nocapture $filter"
