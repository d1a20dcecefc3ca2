# The paper's first cell and task with a NEXTAGE OPEN in the HiroNX's place (`robot` by name).
note: the default recording and task 1, planned and executed for NEXTAGE OPEN
dataset: ../../datasets/recordings/paper_cell
task: ../../datasets/tasks/task1_right_cage_to_table.json
robot: nextage
time_scale: 50
