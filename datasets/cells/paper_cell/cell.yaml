# The paper's first cell as `cellplan run --config` reads it. Paths are relative to this file;
# every setting is also a flag of `cellplan run`, and a flag given wins.
note: the default recording of the paper's first cell, and its task 1
dataset: ../../recordings/paper_cell      # TUM RGB-D folder with camera.yaml (the calibration)
task: ../../tasks/task1_right_cage_to_table.json   # robot, object, its initial pose, the target
out: ../../../out/paper_cell
time_scale: 20                            # hironx-sim runs this much faster than real time
planner:
  seed: 1
  time_limit: 10
limits:
  safety_factor: 1.0                      # on every velocity cap (and squared on accelerations)
  max_velocity: 1.0                       # rad/s
# The operator console (`cellplan ui`): the folder its recordings are picked from, and the task
# (robot, object, the object's initial pose) of each recording; others get the task above.
datasets: ../../recordings
tasks:
  paper_cell: ../../tasks/task1_right_cage_to_table.json
  tray_cell: ../../tasks/task3_tray_to_box_upside_down.json
