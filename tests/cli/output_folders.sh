#!/bin/sh
# Output folders and files of the commands (issue 13): a non-empty folder is refused unless
# --force, DIR/ is DIR, '.' is refused, a file output naming a folder is exit 2, and a failed
# command leaves nothing behind (no .tmp, no empty folder) and never touches an older output.
# Usage: output_folders.sh CELLPLAN DATASETS_DIR TESTS_DATA_DIR WORK_DIR
set -u
cellplan=$1
datasets=$2
data=$3
work=$4
rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 1
recording=$datasets/recordings/paper_cell
task=$datasets/tasks/task1_right_cage_to_table.json
failures=0
check() {  # check DESCRIPTION EXPECTED_EXIT REGEX COMMAND...
  what=$1 expected=$2 regex=$3
  shift 3
  output=$("$@" 2>&1)
  code=$?
  if [ "$code" -ne "$expected" ] || ! printf '%s\n' "$output" | grep -Eq -- "$regex"; then
    echo "FAIL: $what: exit $code (expected $expected), output:"
    printf '%s\n' "$output" | tail -5
    failures=$((failures + 1))
  else
    echo "ok: $what"
  fi
}
nothing_left() {  # nothing_left DESCRIPTION: no temporary or half-written folder in $work
  left=$(ls -A "$work" | grep -E '\.tmp|\.old|^never$' || true)
  if [ -n "$left" ]; then
    echo "FAIL: $1: left behind: $left"
    failures=$((failures + 1))
  else
    echo "ok: $1: nothing left behind"
  fi
}

mkdir keep && echo precious > keep/notes.txt
check "perceive into a non-empty folder is refused" 2 "-o keep: the folder is not empty \(give --force" \
  "$cellplan" perceive "$recording" -o keep
[ "$(cat keep/notes.txt)" = precious ] && [ "$(ls keep)" = notes.txt ] || { echo "FAIL: keep/ was touched"; failures=$((failures + 1)); }
check "perceive -o DIR/ writes DIR" 0 "written to" "$cellplan" perceive "$recording" -o cell/
[ -f cell/scene.json ] || { echo "FAIL: cell/scene.json missing"; failures=$((failures + 1)); }
nothing_left "perceive -o DIR/"
check "perceive again into its own output needs --force" 2 "not empty" "$cellplan" perceive "$recording" -o cell
check "perceive --force replaces the folder" 0 "written to" "$cellplan" perceive "$recording" -o keep --force
[ -f keep/scene.json ] && [ ! -f keep/notes.txt ] || { echo "FAIL: keep/ not replaced whole"; failures=$((failures + 1)); }
mkdir here && cp keep/scene.json here/
check "perceive -o . is refused" 2 "-o \.: is or holds the current folder" sh -c "cd here && '$cellplan' perceive '$recording' -o ."
check "perceive -o FILE is refused" 2 "is a file, not a folder" "$cellplan" perceive "$recording" -o here/scene.json
check "perceive of a random-bytes PCD fails cleanly" 2 "random_bytes.pcd: not a PCD file" \
  "$cellplan" perceive "$data/random_bytes.pcd" -o never
nothing_left "a failed perceive"
check "run of a random-bytes PCD fails cleanly" 2 "random_bytes.pcd: not a PCD file" \
  "$cellplan" run --dataset "$data/random_bytes.pcd" --robot-at auto --out never
nothing_left "a failed run"
check "run into a non-empty folder is refused before any work" 2 "--out keep: the folder is not empty" \
  "$cellplan" run --out keep
mkdir plan_dir
check "plan -o a folder is refused" 2 "--out: output file plan_dir: is a folder" "$cellplan" plan "$task" -o plan_dir
nothing_left "plan -o a folder"
[ -z "$(ls -A plan_dir)" ] || { echo "FAIL: plan_dir/ was touched"; failures=$((failures + 1)); }
check "plan -o a file in a missing folder is refused" 2 "does not exist" "$cellplan" plan "$task" -o no/such/plan.json
check "grasps -o a folder is refused" 2 "is a folder, not a file" "$cellplan" grasps "$datasets/objects/box_5x5x10.obj" -o plan_dir/
check "robot reach --json a folder is refused" 2 "is a folder, not a file" "$cellplan" robot reach --json plan_dir
echo "$failures failure(s)"
[ "$failures" -eq 0 ]
