#!/usr/bin/env bash
# Installs, builds and runs every test (CTest: unit, integration and command-line tests).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
CELLPLAN_WERROR=ON scripts/build.sh
cd build
ctest --output-on-failure -j"${JOBS:-2}"
