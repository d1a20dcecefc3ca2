#!/usr/bin/env bash
# Plans the paper's tasks over SEEDS seeds (default 100) and every task of the project's suite (its
# own seed), and checks every plan as a robot route does (the motion check's proof) and by an
# independent replay of its executed motion every 0.1 mm of its fastest point with exact collision
# tests (build/tests/replay_plans). Two processes at a time. Needs a build (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
SEEDS="${SEEDS:-100}"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
tasks=(datasets/tasks/task1_right_cage_to_table.json datasets/tasks/task2_right_cage_to_left_box.json
       datasets/tasks/task3_tray_to_box_upside_down.json)
suite=(datasets/suites/default/tasks/*.json)
half=$(( ${#suite[@]} / 2 ))
# Task 2 is the slowest: it runs beside tasks 1 and 3; the suite's halves beside each other.
build/tests/replay_plans "$SEEDS" "${tasks[1]}" >"$out/a" &
build/tests/replay_plans "$SEEDS" "${tasks[0]}" "${tasks[2]}" >"$out/b" &
wait
build/tests/replay_plans 0 "${suite[@]:0:$half}" >"$out/c" &
build/tests/replay_plans 0 "${suite[@]:$half}" >"$out/d" &
wait
grep -hv ' passed, \|^plans: ' "$out"/a "$out"/b "$out"/c "$out"/d
passed=0 failed=0
for f in "$out"/a "$out"/b "$out"/c "$out"/d; do
  read -r p _ f2 _ < <(grep ' passed, ' "$f")
  passed=$((passed + p)) failed=$((failed + f2))
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
