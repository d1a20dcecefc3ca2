#!/usr/bin/env bash
# Planning time of two builds of cellplan side by side in one run, on one core: the paper's tasks
# over SEEDS seeds (default 10) and every task of the project's suite (its own seed), each task and
# seed planned by one build then the other, so that the machine's load falls on both alike.
# PAPER_TASKS (names) replaces the paper's three; empty: the suite alone.
# Prints per group the tasks planned and the median and 90th percentile of `cellplan plan`'s own
# "planning:" figure (set-up and graph, the process's start-up left out), and the ratio.
#   tests/bench/plan_before_after.sh BEFORE/build/app/cellplan AFTER/build/app/cellplan [DATASETS]
set -euo pipefail
before=$1 after=$2 datasets=${3:-$(dirname "$0")/../../datasets}
SEEDS=${SEEDS:-10}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
plan() {  # binary task seed -> "seconds found" (found 0/1)
  local line
  local seed=()
  [ "$3" = own ] || seed=(--seed "$3")
  line=$(taskset -c "${CORE:-0}" "$1" plan "$2" "${seed[@]}" -o "$out/plan.json" 2>/dev/null | sed -n 's/^planning: \([0-9.]*\) s$/\1/p' || true)
  [ -n "$line" ] || line=nan
  if [ -s "$out/plan.json" ]; then echo "$line 1"; else echo "$line 0"; fi
  rm -f "$out/plan.json"
}
stats() {  # file -> "planned/n median p90"
  local n ok sorted m
  n=$(wc -l <"$1")
  ok=$(awk '$2 == 1' "$1" | wc -l)
  sorted=$(awk '$1 != "nan" {print $1}' "$1" | sort -g)
  m=$(echo "$sorted" | wc -l)
  echo "$ok/$n $(echo "$sorted" | sed -n "$(((m + 1) / 2))p") $(echo "$sorted" | sed -n "$(((m * 9 + 9) / 10))p")"
}
group() {  # name tasks...
  local name=$1; shift
  : >"$out/b"; : >"$out/a"
  for task in "$@"; do
    for seed in $seeds; do
      plan "$before" "$task" "$seed" >>"$out/b"
      plan "$after" "$task" "$seed" >>"$out/a"
    done
  done
  read -r bp bm b9 <<<"$(stats "$out/b")"
  read -r ap am a9 <<<"$(stats "$out/a")"
  printf '%-34s before: %7s planned, median %6.3f s, p90 %6.3f s | after: %7s planned, median %6.3f s, p90 %6.3f s | ratio median %.2f, p90 %.2f\n' \
    "$name" "$bp" "$bm" "$b9" "$ap" "$am" "$a9" "$(echo "$am / $bm" | bc -l)" "$(echo "$a9 / $b9" | bc -l)"
}
seeds=$(seq 1 "$SEEDS")
for task in ${PAPER_TASKS-task1_right_cage_to_table task2_right_cage_to_left_box task3_tray_to_box_upside_down}; do
  group "$task (x$SEEDS seeds)" "$datasets/tasks/$task.json"
done
seeds=own
group "suite: $(ls "$datasets"/suites/default/tasks/*.json | wc -l) tasks" "$datasets"/suites/default/tasks/*.json
