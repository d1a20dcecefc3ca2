# A robot the datasets do not hold: refused by name, with the known ones.
dataset: ../../datasets/recordings/paper_cell
robot: kuka
