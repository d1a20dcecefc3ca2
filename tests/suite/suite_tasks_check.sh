#!/bin/sh
# Every task of a suite reads and is what its "suite" block says: `cellplan task check` exit 0 for
# an expected-feasible task, 0 or 1 for an infeasible one (never 2, bad input).
# Usage: suite_tasks_check.sh CELLPLAN SUITE_DIR
set -u
cellplan=$1
suite=$2
failures=0
count=0
for task in "$suite"/tasks/*.json; do
  count=$((count + 1))
  output=$("$cellplan" task check "$task" 2>&1)
  code=$?
  if grep -q '"expect": "infeasible"' "$task"; then allowed="0 1"; else allowed="0"; fi
  case " $allowed " in
    *" $code "*) ;;
    *)
      echo "FAIL: $task: task check exit $code (expected $allowed):"
      printf '%s\n' "$output" | tail -3
      failures=$((failures + 1))
      ;;
  esac
done
if [ "$count" -eq 0 ]; then
  echo "FAIL: no tasks in $suite/tasks"
  exit 1
fi
echo "$count tasks checked, $failures not as their suite block says"
[ "$failures" -eq 0 ]
