#!/usr/bin/env bash
# The same task and seed give the same plan in two processes: every random choice of the planner
# (the places and hand-over poses it samples, SBL, the shortcutter) comes from the seed, and SBL
# stops after a count of iterations, not a time. Usage: same_seed_same_plan.sh CELLPLAN TASK SEED
set -euo pipefail
cellplan="$1" task="$2" seed="$3"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
for run in a b; do
  "$cellplan" plan "$task" --seed "$seed" -o "$dir/$run.json" >"$dir/$run.out" 2>&1 || { cat "$dir/$run.out"; exit 1; }
done
# The steps (kinds, arms, grasps, every waypoint) must match; the timings in stats may not.
python3 - "$dir/a.json" "$dir/b.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
if a["steps"] != b["steps"] or a["style"] != b["style"]:
    print("the two plans differ:", a["style"], len(a["steps"]), "steps /", b["style"], len(b["steps"]), "steps")
    sys.exit(1)
print("same plan twice:", a["style"], len(a["steps"]), "steps")
PY
