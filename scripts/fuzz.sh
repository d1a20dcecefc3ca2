#!/usr/bin/env bash
# Runs named fuzz campaigns, each for a given number of seconds (default 600), one after another,
# at low priority.
#   scripts/fuzz.sh [SECONDS] [CAMPAIGN...]     (no campaign: all of them)
# Campaigns: a name and the test that runs it for $CELLPLAN_FUZZ_SECONDS. Add yours to the table.
#   protocol  hironx-sim's JSON-RPC protocol (tests/execution/test_simulator_stress.cpp)
#   readers   every reader of user files (tests/fuzz/test_reader_fuzz.cpp): pcd ascii, binary and
#             binary_compressed, depth png, obj, ply, scene.json, task.json, camera.yaml, cell.yaml,
#             and the three pcd ones again against PCL's reader; SECONDS is each campaign's share
# Each prints the inputs tried and the resident memory at its start and end, and fails on the
# first crash, hang or wrong exception. Needs a build (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
declare -A campaigns=(
  [protocol]="build/tests/test_simulator_stress --gtest_filter=SimulatorFuzz.*"
  [readers]="build/tests/test_reader_fuzz"
)
seconds=${1:-600}
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "fuzz: SECONDS must be a whole number, got '$seconds'" >&2; exit 2; }
shift || true
names=("$@")
[ ${#names[@]} -gt 0 ] || names=("${!campaigns[@]}")
for name in "${names[@]}"; do
  [ -n "${campaigns[$name]:-}" ] || { echo "fuzz: no campaign '$name' (have: ${!campaigns[*]})" >&2; exit 2; }
done
for name in "${names[@]}"; do
  binary=${campaigns[$name]%% *}
  cmake --build build --target "$(basename "$binary")" -j"${JOBS:-2}" >/dev/null
  echo "fuzz: campaign $name for $seconds s"
  # shellcheck disable=SC2086  # the table's commands are split into their words on purpose
  # A new seed each call (CTest's runs repeat a fixed one); the test prints it to repeat a find.
  CELLPLAN_FUZZ_SEED=${CELLPLAN_FUZZ_SEED:-random} CELLPLAN_FUZZ_SECONDS=$seconds nice ${campaigns[$name]}
done
