#!/usr/bin/env bash
# The main job on the embedded default: install, build, then `cellplan run`: perceive the default
# recording of the paper's cell, plan task 1 in it, execute on a hironx-sim it starts and stops
# itself, and write out/run/ with report.html. Extra arguments go to `cellplan run`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
exec build/app/cellplan run --out out/run --force "$@"
