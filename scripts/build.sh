#!/usr/bin/env bash
# Configures and builds the project in ./build (Release, ccache when present, two jobs;
# CELLPLAN_WERROR=ON makes warnings errors, as the tests' run does).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON -DCELLPLAN_WERROR="${CELLPLAN_WERROR:-OFF}" >/dev/null
cmake --build build -j"${JOBS:-2}"
