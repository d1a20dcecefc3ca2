#!/usr/bin/env bash
# Builds the dataset recorder and records the two default datasets into datasets/recordings/ from
# the committed cells (datasets/cells/, written by generate_cells.py). The noise is seeded, so a
# re-run writes byte-identical files: `git status datasets/recordings` stays clean.
# BUILD_DIR picks another build folder than ./build (scripts/build.sh's), JOBS the parallel jobs.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build}"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON >/dev/null
cmake --build "$BUILD_DIR" -j"${JOBS:-2}" --target cellplan-record
RECORD="$BUILD_DIR/datasets/recorder/cellplan-record"
BOX=datasets/objects/box_5x5x10.obj
# The HiroNX in view, as in a real recording of the cell, parked at its named pose "off" (arms
# folded back): at "initial" its hands hide parts of the cage and the box from this sweep
# (datasets/recordings/README.md). Its joint angles go to joint_states.txt.
ROBOT=datasets/robots/hironx/hironx.robot.json

# The paper's first cell with the object lying in the right cage, at the initial pose of
# datasets/tasks/task1_right_cage_to_table.json.
"$RECORD" datasets/cells/paper_cell/scene.json -o datasets/recordings/paper_cell --frames 10 --seed 1 --robot "$ROBOT" --robot-pose off --floor=-0.9 \
  --object "$BOX" --object-pose 0.28,-0.28,-0.175,0,1.5707963267948966,0

# The tray cell with the object standing upright in the tray: the mesh's z is its 10 cm axis and
# its origin the middle, so 5 cm above the tray's floor (z = -0.19).
"$RECORD" datasets/cells/tray_cell/scene.json -o datasets/recordings/tray_cell --frames 10 --seed 1 --robot "$ROBOT" --robot-pose off --floor=-0.9 \
  --object "$BOX" --object-pose 0.30,-0.32,-0.14,0,0,0
