#!/usr/bin/env bash
# Set up flexdyn in ./.venv on a fresh machine.
#   ./setup.sh          the package and what `flexdyn` needs, with the fast sparse Cholesky (CHOLMOD) for the FE
#                       eigen-solve: Debian's SuiteSparse and OpenBLAS, scikit-sparse built against them
#   ./setup.sh --test   also the test tools and the system packages the tests use
#                       (Debian's calculix-ccx as the independent FE reference, chromium for the report test)
set -euo pipefail
cd "$(dirname "$0")"
with_tests=0
[ "${1:-}" = "--test" ] && with_tests=1

# CHOLMOD: SuiteSparse's headers and libraries for scikit-sparse's build, and OpenBLAS as the system BLAS (on
# Debian's reference BLAS CHOLMOD's supernodal factorisations of 3D models are 4-5 times slower)
need=()
if command -v dpkg-query >/dev/null; then
  for p in libsuitesparse-dev libopenblas0-pthread; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || need+=("$p")
  done
fi
if [ "${#need[@]}" -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
  else
    echo "setup.sh: ${need[*]} missing, so the FE eigen-solve falls back to SuperLU (slower in 3D); install" \
      "with: sudo apt-get install ${need[*]}" >&2
  fi
fi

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
test_extra=""
[ "$with_tests" = 1 ] && test_extra="test"
cholmod=0  # scikit-sparse builds from source against the system's SuiteSparse: an extra, not a dependency
if [ -e /usr/include/suitesparse/cholmod.h ]; then
  .venv/bin/python -m pip install -q -e ".[cholmod${test_extra:+,$test_extra}]" && cholmod=1 \
    || echo "setup.sh: scikit-sparse did not build against SuiteSparse; flexdyn falls back to SuperLU" >&2
fi
[ "$cholmod" = 1 ] || .venv/bin/python -m pip install -q -e ".${test_extra:+[$test_extra]}"

# Byte-compile flexdyn's own sources, as pip does for a package it installs (an editable install is not): where
# Python may not write bytecode (PYTHONDONTWRITEBYTECODE, a read-only tree) it would otherwise compile every
# module again at each start, about 0.5 s of every command (bench/cli_startup.py)
.venv/bin/python -m compileall -q src >/dev/null
