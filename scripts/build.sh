#!/usr/bin/env bash
# Configures and builds the project in ./build (Release, ccache when present, two jobs;
# CELLPLAN_WERROR=ON makes warnings errors, as the tests' run does).
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache's hits from any clone of the project: paths taken relative to its root.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON -DCELLPLAN_WERROR="${CELLPLAN_WERROR:-OFF}" >/dev/null
cmake --build build -j"${JOBS:-2}"
