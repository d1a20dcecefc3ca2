#!/usr/bin/env bash
# The main job on the embedded default: install, build, then the reachability report of both
# HiroNX arms over a table in front of the robot. Extra arguments go to `cellplan robot reach`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
exec build/app/cellplan robot reach "$@"
