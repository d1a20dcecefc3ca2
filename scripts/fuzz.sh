#!/usr/bin/env bash
# Bounded random fuzz campaigns, each for SECONDS (default 60), one after the other, at low
# priority. Campaigns by name (default: all of them):
#   readers   every reader of user files (tests/fuzz/test_reader_fuzz.cpp): pcd ascii, binary and
#             binary_compressed, depth png, obj, ply, scene.json, task.json, camera.yaml, cell.yaml
#             (SECONDS is each reader's share: 10 readers)
# Needs a build (scripts/build.sh). Prints per campaign the inputs tried, refused and read, and the
# resident memory at its start and end; exits non-zero on the first crash, hang or wrong exception.
#   scripts/fuzz.sh 600 readers     # ten minutes per reader
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
campaigns=("$@")
[ ${#campaigns[@]} -eq 0 ] && campaigns=(readers)
for campaign in "${campaigns[@]}"; do
  case "$campaign" in
    readers)
      cmake --build build --target test_reader_fuzz -j2 >/dev/null
      CELLPLAN_FUZZ_SECONDS=$seconds nice build/tests/test_reader_fuzz 2>&1 | grep -E "inputs|FAILED|Failure|threw|hang|ai_assert"
      ;;
    *)
      echo "unknown campaign '$campaign' (known: readers)" >&2
      exit 2
      ;;
  esac
done
