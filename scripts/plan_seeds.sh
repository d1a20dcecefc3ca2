#!/usr/bin/env bash
# Plans each of the paper's tasks over many seeds, one process per seed (a seed gives the same
# plan in two processes; within one process SBL's paths are not yet bit-identical), and prints the success rate, the styles and re-grasp counts, the median and
# 90th-percentile wall time of planning, and how many of the plans pass the motion check that every
# route to a robot makes (a dry run of each, not timed). SEEDS (default 100) sets how many, TASKS
# which. Needs a build (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
SEEDS="${SEEDS:-100}"
CELLPLAN=build/app/cellplan
plan_file=$(mktemp --suffix=.plan.json)
trap 'rm -f "$plan_file"' EXIT
for task in ${TASKS:-task1_right_cage_to_table task2_right_cage_to_left_box task3_tray_to_box_upside_down}; do
  ok=0; checked=0; times=(); styles=()
  for seed in $(seq 1 "$SEEDS"); do
    start=$(date +%s.%N)
    if out=$(taskset -c ${CORE:-0} "$CELLPLAN" plan "datasets/tasks/$task.json" --seed "$seed" -o "$plan_file" 2>/dev/null); then
      times+=("$(echo "$(date +%s.%N) - $start" | bc)")
      ok=$((ok + 1))
      styles+=("$(echo "$out" | sed -n 's/^plan: style \([^,]*\), \([0-9]*\) re-grasp.*/\1:\2/p')")
      if "$CELLPLAN" execute "$plan_file" --dry-run >/dev/null 2>&1; then checked=$((checked + 1)); fi
    else
      times+=("$(echo "$(date +%s.%N) - $start" | bc)")
    fi
  done
  sorted=$(printf '%s\n' "${times[@]}" | sort -g)
  median=$(echo "$sorted" | sed -n "$(( (SEEDS + 1) / 2 ))p")
  p90=$(echo "$sorted" | sed -n "$(( (SEEDS * 9 + 9) / 10 ))p")
  echo "$task: $ok/$SEEDS planned, $checked pass the motion check; median ${median} s, p90 ${p90} s (wall, process included); styles: $(printf '%s\n' "${styles[@]}" | sort | uniq -c | tr -s ' ' | tr '\n' ';')"
done
