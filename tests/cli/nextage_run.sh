#!/bin/sh
# cell.yaml's `robot: nextage` end to end: `cellplan run` perceives, plans and executes task 1 for
# NEXTAGE OPEN (on a hironx-sim running NEXTAGE's model); its plan.json names the robot, so the
# plan is refused for HiroNX (7 mm apart at the wrists) and passes the dry run for NEXTAGE.
# Usage: nextage_run.sh CELLPLAN SOURCE_DIR WORK_DIR
set -u
cellplan=$1 source=$2 work=$3
out=$work/run_nextage
fail() { echo "FAIL: $*"; exit 1; }
summary=$("$cellplan" run --config "$source/tests/data/nextage_cell.yaml" --out "$out" --force 2>&1) || { echo "$summary"; fail "run exited $?"; }
echo "$summary"
echo "$summary" | grep -q "^robot: NextageOpen (.*robots/nextage/nextage.robot.json)" || fail "the run did not use NEXTAGE OPEN"
echo "$summary" | grep -Eq "object put down 0\.[0-9] mm, 0\.[0-9] deg from the planned placement, measured by hironx-sim" || fail "the object was not placed"
grep -q '"robot": "NextageOpen"' "$out/plan.json" || fail "plan.json does not name NEXTAGE OPEN"
refused=$("$cellplan" execute "$out/plan.json" --dry-run 2>&1)
code=$?
echo "$refused"
[ "$code" -eq 2 ] || fail "the NEXTAGE plan was not refused for HiroNX (exit $code)"
echo "$refused" | grep -q "made for the robot 'NextageOpen', not 'HiroNX'" || fail "the refusal does not say why"
done=$("$cellplan" execute "$out/plan.json" --dry-run --robot "$source/datasets/robots/nextage/nextage.robot.json" 2>&1) ||
  { echo "$done"; fail "the dry run for NEXTAGE failed"; }
echo "$done" | tail -1
echo "$done" | grep -q "^plan done: " || fail "the dry run did not finish"
echo PASS
