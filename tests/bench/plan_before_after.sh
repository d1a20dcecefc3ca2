#!/usr/bin/env bash
# Planning time of two builds of cellplan side by side in one run, on one core: the paper's tasks
# over SEEDS seeds (default 10) and every task of the project's suite (its own seed), each task and
# seed planned by one build then the other, so that the machine's load falls on both alike.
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
  line=$(taskset -c "${CORE:-0}" "$1" plan "$2" ${3:+--seed "$3"} -o "$out/plan.json" 2>/dev/null | sed -n 's/^planning: \([0-9.]*\) s$/\1/p' || true)
  [ -n "$line" ] || line=nan
  if [ -s "$out/plan.json" ]; then echo "$line 1"; else echo "$line 0"; fi
  rm -f "$out/plan.json"
}
stats() {  # file -> "planned/n median p90"
  awk '{n++; if ($2) ok++; if ($1 != "nan") t[m++] = $1} END {
    asort(t); med = t[int((m + 1) / 2)]; p90 = t[int((m * 9 + 9) / 10)];
    printf "%d/%d %.3f %.3f", ok, n, med, p90 }' "$1"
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
for task in task1_right_cage_to_table task2_right_cage_to_left_box task3_tray_to_box_upside_down; do
  group "$task (x$SEEDS seeds)" "$datasets/tasks/$task.json"
done
seeds=""
group "suite: $(ls "$datasets"/suites/default/tasks/*.json | wc -l) tasks" "$datasets"/suites/default/tasks/*.json
