#!/usr/bin/env bash
# Installs Debian's `prometheus` package (the server and `promtool`) where it is missing, for the
# exporter's end-to-end test (tests/test_export_prometheus.py). Idempotent: does nothing when both
# commands are already on PATH. Needs root (or sudo) and the Debian archive; where neither is
# available it says so and exits 0, and the test is skipped with that reason.
set -uo pipefail

have() { command -v "$1" >/dev/null 2>&1; }

if have prometheus && have promtool; then
    echo "install_prometheus: prometheus and promtool are already installed"
    exit 0
fi
if ! have apt-get; then
    echo "install_prometheus: no apt-get on this machine; install Prometheus by hand" \
         "(the Prometheus test will be skipped)" >&2
    exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    if have sudo && sudo -n true 2>/dev/null; then
        SUDO="sudo -n"
    else
        echo "install_prometheus: not root and no password-less sudo; run as root:" \
             "apt-get install prometheus (the Prometheus test will be skipped)" >&2
        exit 0
    fi
fi
export DEBIAN_FRONTEND=noninteractive
# The package's post-install starts a service where an init system runs; a container has none.
# policy-rc.d exit 101 keeps it from starting one during the install.
POLICY=/usr/sbin/policy-rc.d
MADE_POLICY=""
if [ ! -e "$POLICY" ]; then
    printf '#!/bin/sh\nexit 101\n' | $SUDO tee "$POLICY" >/dev/null && $SUDO chmod +x "$POLICY" \
        && MADE_POLICY=1
fi
status=0
$SUDO apt-get update -q || status=$?
if [ "$status" -eq 0 ]; then
    $SUDO apt-get install -y -q --no-install-recommends prometheus || status=$?
fi
if [ -n "$MADE_POLICY" ]; then
    $SUDO rm -f "$POLICY"
fi
if [ "$status" -ne 0 ] || ! have prometheus || ! have promtool; then
    echo "install_prometheus: could not install Debian's prometheus package (apt-get status" \
         "$status); the Prometheus test will be skipped" >&2
    exit 0
fi
echo "install_prometheus: installed $(prometheus --version 2>&1 | head -n 1)"
