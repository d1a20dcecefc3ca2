#pragma once
// What the dataset readers (dataset_reader.h) share beyond the public interface.
#include "perception/dataset.h"
#include "perception/dataset_reader.h"

namespace cellplan::perception {

// The bag reader (bag_dataset.cpp), whose ROS part is a module loaded on first use.
const DatasetReader& bagReader();

// Gives every frame the joint state nearest its timestamp and the dataset the states; throws
// InputError naming states.file when none lies within kMaxJointStateOffset of a frame.
void attachJointStates(Dataset& dataset, JointStates states);

}  // namespace cellplan::perception
