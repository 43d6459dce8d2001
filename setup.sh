#!/usr/bin/env bash
# Set up flexdyn in ./.venv on a fresh machine.
#   ./setup.sh          the package and what `flexdyn` needs
#   ./setup.sh --test   also the test tools and the system packages the tests use
#                       (Debian's calculix-ccx as the independent FE reference, chromium for the report test)
set -euo pipefail
cd "$(dirname "$0")"
with_tests=0
[ "${1:-}" = "--test" ] && with_tests=1

if [ "$with_tests" = 1 ] && { ! command -v ccx >/dev/null || ! command -v chromium >/dev/null; }; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq calculix-ccx chromium >/dev/null
  else
    echo "setup.sh: calculix-ccx and chromium are missing; install them with: sudo apt-get install calculix-ccx chromium" >&2
  fi
fi

[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
if [ "$with_tests" = 1 ]; then
  .venv/bin/python -m pip install -q -e '.[test]'
else
  .venv/bin/python -m pip install -q -e .
fi
