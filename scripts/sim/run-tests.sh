#!/usr/bin/env bash
# Runs the simulator tests against a real, headless Aseba playground: the driver's
# (crates/robot/tests/sim*.rs), the .aesl export's (crates/step-program/tests/sim_aesl.rs),
# calibration's (crates/calibration/tests/sim_calibrate.rs) and the hpl command's
# (crates/cli/tests/sim_cli.rs, and sim_fleet.rs with several robots and clients) and the
# classroom server's (crates/classroom/tests/sim_classroom.rs, and browser.rs in headless
# Chromium; its screenshots go to target/screenshots), with the harness of
# crates/robot-testkit. The playground listens on 0.0.0.0, so the tests run inside private network
# and PID namespaces: only the loopback exists there, and every process started inside is
# killed when the run ends (unshare --kill-child, PID namespace), whatever happens.
#
# The tests are built first, outside the namespace (cargo may need crates.io), then run inside
# with --offline. Needs the tools that scripts/sim/install.sh installs, and root (or
# unprivileged user namespaces). Honours CARGO_TARGET_DIR and extra cargo test arguments after
# `--`, e.g. `scripts/sim/run-tests.sh -- dropping`.
set -euo pipefail
cd "$(dirname "$0")/../.."

for tool in asebaplayground asebaswitch dbus-daemon gdbus unshare ip timeout chromium chromedriver; do
  command -v "$tool" >/dev/null || {
    echo "run-tests.sh: $tool is missing: run scripts/sim/install.sh" >&2
    exit 1
  }
done

# One cargo command for all suites, the same outside (build) and inside (run, offline), so that
# nothing is rebuilt inside the namespace.
tests=(-p hpl-robot -p hpl-step-program -p hpl-calibration -p hpl-cli -p hpl-classroom
  --test sim --test sim_runs --test sim_aesl --test sim_calibrate --test sim_cli --test sim_fleet
  --test sim_classroom --test browser)

echo "== building the simulator tests"
cargo test "${tests[@]}" --no-run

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
    HPL_SIM=1 cargo test --offline ${tests[*]} -- --ignored --test-threads=1 --nocapture $filter"
