#!/bin/sh
# `cellplan batch` (issue 18): every job listed in summary.jsonl and summary.html; a job's process
# killed mid-way (SIGKILL to the pid in its job.pid) fails that job alone, with the reason; a
# second call runs only that job again and leaves every job done; bad input is exit 2.
# Usage: batch.sh CELLPLAN DATASETS_DIR WORK_DIR
set -u
cellplan=$1 datasets=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
ok() { echo "ok: $*"; }

recording=$datasets/recordings/paper_cell
task1=$datasets/tasks/task1_right_cage_to_table.json
unreachable=$datasets/tasks/task_unreachable_target.json

# One at a time, so that the first job (the recording: perceived, planned, executed on its own
# hironx-sim) is the one running when it is killed; then two tasks planned (and executed) in their scenes.
"$cellplan" batch "$recording" "$task1" "$unreachable" --out out --jobs 1 > first.out 2> first.err &
batch=$!
pid=
for _ in $(seq 1 600); do
  pid=$(cat out/jobs/paper_cell-*/job.pid 2>/dev/null || true)
  [ -n "$pid" ] && break
  sleep 0.05
done
if [ -z "$pid" ]; then
  fail "no job.pid of the recording's job appeared"
else
  sleep 0.5  # mid-way: perceiving
  kill -KILL "$pid" && ok "killed the recording's job (pid $pid)"
fi
wait $batch
code=$?
cat first.err
[ "$code" -eq 1 ] && ok "first call: exit 1 (a job failed)" || fail "first call: exit $code, expected 1"
[ "$(wc -l < out/summary.jsonl)" -eq 3 ] && ok "summary.jsonl lists the 3 jobs" || fail "summary.jsonl: $(wc -l < out/summary.jsonl) lines"
grep '"job":"paper_cell-' out/summary.jsonl | grep -q '"exit":137,.*"reason":"killed (signal 9)' &&
  ok "the killed job failed: killed (signal 9)" || fail "the killed job's line: $(grep paper_cell- out/summary.jsonl)"
grep '"job":"task_unreachable_target-' out/summary.jsonl | grep -q '"exit":1,.*"reason":"no plan: ' &&
  ok "the unreachable task is a job result: exit 1, no plan" || fail "unreachable: $(grep unreachable out/summary.jsonl)"
grep '"job":"task1_right_cage_to_table-' out/summary.jsonl | grep -q '"exit":0,.*"placement_error_mm":.*"style":"right"' &&
  ok "task 1 done: its placement error and style" || fail "task 1's line: $(grep task1 out/summary.jsonl)"
for name in paper_cell task1_right_cage_to_table task_unreachable_target; do
  grep -q "$name-" out/summary.html || fail "summary.html does not list $name"
done
grep -q "<svg" out/summary.html && ok "summary.html has its figures" || fail "summary.html has no figure"
[ -z "$(ls out/jobs/*/job.pid 2>/dev/null)" ] && ok "no job.pid left" || fail "job.pid left: $(ls out/jobs/*/job.pid)"

# Again: only the killed job runs.
"$cellplan" batch "$recording" "$task1" "$unreachable" --out out --jobs 1 > second.out 2> second.err
code=$?
cat second.err
grep -q "3 jobs, 2 complete already (skipped), 1 to run" second.err && ok "second call skips the 2 complete jobs" ||
  fail "second call's plan: $(head -1 second.err)"
[ "$(grep -c 'batch: start ' second.err)" -eq 1 ] && grep -q "batch: start paper_cell-" second.err &&
  ok "second call started only the killed job" || fail "second call started: $(grep 'batch: start' second.err)"
[ "$code" -eq 1 ] && ok "second call: exit 1 (the unreachable task is still a failed job)" || fail "second call: exit $code"
[ "$(wc -l < out/summary.jsonl)" -eq 3 ] && ok "summary.jsonl still lists the 3 jobs, once each" || fail "summary.jsonl: $(cat out/summary.jsonl)"
grep '"job":"paper_cell-' out/summary.jsonl | grep -q '"exit":0,' && ok "the recording's job is done now" ||
  fail "the recording's job: $(grep paper_cell- out/summary.jsonl)"
[ -f out/jobs/paper_cell-*/summary.json ] && [ -f out/jobs/paper_cell-*/plan.json ] && [ -f out/jobs/paper_cell-*/execution.log ] &&
  ok "its folder has summary.json, plan.json and execution.log" || fail "its folder: $(ls out/jobs/paper_cell-*)"

# A folder: its task files and recordings, a suite's tasks/ one level down; other files passed
# over. --no-execute: planned only, no execution time or placement error.
mkdir -p mixed/suite/tasks
ln -s "$unreachable" mixed/unreachable.json
ln -s "$task1" mixed/suite/tasks/task1_right_cage_to_table.json
echo 'notes' > mixed/README.md
"$cellplan" batch mixed --out mixed_out --no-execute > mixed.out 2> mixed.err
[ "$(wc -l < mixed_out/summary.jsonl)" -eq 2 ] && ok "a folder: its task and its suite's task, nothing else" ||
  fail "the folder's jobs: $(cat mixed_out/summary.jsonl)"
grep '"job":"task1_right_cage_to_table-' mixed_out/summary.jsonl | grep -q '"execution_s":0.0,"exit":0,' &&
  ! grep -q placement_error mixed_out/summary.jsonl && ok "--no-execute: planned, not executed" ||
  fail "--no-execute: $(cat mixed_out/summary.jsonl)"

# A job past its time limit (its motion at 1/100 of real time takes minutes) is killed and failed
# with that reason; the batch goes on.
"$cellplan" batch "$recording" "$unreachable" --out limited --time-limit 5 --time-scale 0.01 > limited.out 2> limited.err
grep '"job":"paper_cell-' limited/summary.jsonl | grep -q '"exit":137,.*"reason":"time limit 5 s"' &&
  ok "a job past --time-limit 5 failed: time limit 5 s" || fail "the limited job: $(cat limited.err)"
grep '"job":"task_unreachable_target-' limited/summary.jsonl | grep -q '"exit":1,' && ok "the other job still ran" ||
  fail "the other job: $(cat limited/summary.jsonl)"

# Bad input: exit 2 with the reason, before any job runs.
check2() {  # check2 DESCRIPTION REGEX ARGS...
  what=$1 regex=$2
  shift 2
  output=$("$cellplan" batch "$@" 2>&1)
  c=$?
  if [ "$c" -eq 2 ] && printf '%s\n' "$output" | grep -Eq -- "$regex"; then ok "$what"; else fail "$what: exit $c: $output"; fi
}
echo '{"format": "cellplan.task", "version": 1, "name": "broken"}' > broken_task.json
echo 'notes' > notes.txt
mkdir empty
check2 "a missing source" "no_such_recording: no such file or folder" no_such_recording --out bad
check2 "a file that is neither recording nor task" "notes.txt: neither a recording" notes.txt --out bad
check2 "a bad task file" "broken_task.json" broken_task.json --out bad
check2 "a folder without recordings or tasks" "empty: no recordings or tasks" empty --out bad
check2 "--jobs 0" "--jobs" "$task1" --out bad --jobs 0
check2 "no --out" "--out is required" "$task1"
check2 "--out inside a source" "inside the source" "$datasets/tasks" --out "$datasets/tasks/out"
[ ! -e bad ] && ok "nothing written for bad input" || fail "bad input wrote $(ls bad)"

echo "$failures failure(s)"
[ "$failures" -eq 0 ]
