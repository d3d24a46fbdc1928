#!/usr/bin/env bash
# Installs what the simulator tests (scripts/sim/run-tests.sh) need on Debian, when missing:
# the Aseba playground and switch (aseba), a D-Bus daemon (dbus) and gdbus (libglib2.0-bin) for
# the robot's ground-truth pose, python3-dbus for the reference scripts, unshare (util-linux,
# always there) and ip (iproute2) for the private network namespace, and the en_US.UTF-8 locale,
# which Aseba's compiler hard-codes (aseba/common/utils/utils.cpp); and for the classroom
# app's browser test, headless Chromium with its WebDriver (chromium, chromium-driver).
# Run as root. Every network step is bounded by `timeout`.
set -euo pipefail

missing=()
command -v asebaplayground >/dev/null && command -v asebaswitch >/dev/null || missing+=(aseba)
command -v dbus-daemon >/dev/null || missing+=(dbus)
command -v gdbus >/dev/null || missing+=(libglib2.0-bin)
command -v ip >/dev/null || missing+=(iproute2)
command -v locale-gen >/dev/null || missing+=(locales)
/usr/bin/python3 -c 'import dbus' 2>/dev/null || missing+=(python3-dbus)
command -v chromium >/dev/null || missing+=(chromium)
command -v chromedriver >/dev/null || missing+=(chromium-driver)

if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing ${missing[*]}"
  if [ "$(id -u)" != 0 ]; then
    echo "install.sh: need root to install ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  timeout 300 apt-get update -qq
  timeout 900 apt-get install -y -qq "${missing[@]}" >/dev/null
fi

if ! locale -a 2>/dev/null | grep -qi '^en_US\.utf-\?8$'; then
  echo "== generating the en_US.UTF-8 locale"
  if [ "$(id -u)" != 0 ]; then
    echo "install.sh: need root to generate the en_US.UTF-8 locale" >&2
    exit 1
  fi
  grep -q '^en_US.UTF-8 UTF-8' /etc/locale.gen 2>/dev/null || echo 'en_US.UTF-8 UTF-8' >>/etc/locale.gen
  timeout 300 locale-gen >/dev/null
fi

for tool in asebaplayground asebaswitch dbus-daemon gdbus unshare ip timeout chromium chromedriver; do
  command -v "$tool" >/dev/null || { echo "install.sh: $tool is still missing" >&2; exit 1; }
done
echo "== simulator tools present"
