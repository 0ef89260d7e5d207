#!/bin/sh
# Install vrs_nb with its test tools and run every test (the README's second command).
# Installs Debian's chromium for the browser test when it is missing (needs root
# or sudo); Python playwright drives it (never `playwright install`).
set -eu
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1; then
    SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO apt-get install -y chromium >/dev/null 2>&1 || { $SUDO apt-get update >/dev/null && $SUDO apt-get install -y chromium >/dev/null; }
fi
python -m pip install -q -e ".[test]"
python -m pytest -n 2 --durations=15 "$@"
