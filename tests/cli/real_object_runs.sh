#!/bin/sh
# A real object picked on real frames: `cellplan run --robot-at auto --object auto` on each
# labelled mOSD frame. Each run is either done, with a perceived object moved, its outcome measured
# by hironx-sim (within 2 mm) and the unseen space made an obstacle, or a failure (exit 1) whose
# folder holds a report naming the reason; never another exit. One frame at least is done (3 of 9
# at this writing; the others: objects the HiroNX hand cannot grasp or reach where they stand, no
# free spot to put one down, no plan in time: planning's time limits make the count vary a little
# with the machine's load, so the floor is one, not three).
# Exit 77 when the frames are absent.
# Usage: real_object_runs.sh CELLPLAN MOSD_DIR WORK_DIR
set -u
cellplan=$1 frames=$2 work=$3
fail() { echo "FAIL: $*"; exit 1; }
[ -d "$frames" ] || { echo "$frames absent: the shared real data is not on this machine"; exit 77; }
mkdir -p "$work"
done=0 failed=0
for f in "$frames"/learn*.pcd; do
  name=$(basename "$f" .pcd)
  out=$work/$name
  text=$("$cellplan" run --robot-at auto --object auto --dataset "$f" --out "$out" --force --time-scale 50 2>&1)
  code=$?
  summary=$(cat "$out/summary.json" 2>/dev/null)
  case $code in
    0)
      echo "$text" | grep -Eq "object put down [01]\.[0-9] mm, [0-9.]+ deg from the planned placement, measured by hironx-sim" ||
        fail "$name: done but the outcome was not measured: $text"
      echo "$summary" | grep -q '"placement_measured_by":"hironx-sim"' || fail "$name: summary.json has no measured outcome"
      echo "$summary" | grep -q '"source":"perceived"' || fail "$name: the object moved was not a perceived one"
      grep -q '"unknown_boxes": [1-9]' "$out/cell/scene.json" || fail "$name: the unseen space is no obstacle"
      echo "$name: done: $(echo "$text" | grep 'object put down')"
      done=$((done + 1)) ;;
    1)
      reason=$(echo "$text" | sed -n 's/^run failed: //p')
      [ -n "$reason" ] || fail "$name: exit 1 without a reason: $text"
      grep -q "Failed in" "$out/report.html" || fail "$name: the failed run left no report"
      echo "$name: failed: $reason" | cut -c1-200
      failed=$((failed + 1)) ;;
    *) fail "$name: exit $code: $text" ;;
  esac
done
total=$((done + failed))
echo "$done of $total frames done, $failed failed with a reason"
[ "$done" -ge 1 ] || fail "no real object was picked on any frame"
