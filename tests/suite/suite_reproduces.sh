#!/bin/sh
# The checked-in suite is what its generator writes: regenerated with the same seed (and this
# cellplan's task check) into a temporary folder laid out as datasets/ is, then compared byte for byte.
# Usage: suite_reproduces.sh CELLPLAN DATASETS_DIR WORK_DIR. Exit 77 (skipped) without python3.
set -u
cellplan=$1
datasets=$2
work=$3
if ! command -v python3 >/dev/null 2>&1; then
  echo "SKIP: python3 is not installed: the suite's generator cannot run"
  exit 77
fi
suite=$datasets/suites/default
seed=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["seed"])' "$suite/suite.json") || exit 1
rm -rf "$work"
mkdir -p "$work/suites"
ln -s "$datasets/robots" "$work/robots"  # the tasks name the robot ../../../robots/hironx/
python3 "$datasets/suites/generate_suite.py" --seed "$seed" --cellplan "$cellplan" --out "$work/suites/default" || exit 1
if ! diff -r "$suite" "$work/suites/default"; then
  echo "FAIL: the generator (seed $seed) does not reproduce $suite: run it again and check the difference in"
  exit 1
fi
echo "ok: seed $seed reproduces $suite"
rm -rf "$work"
