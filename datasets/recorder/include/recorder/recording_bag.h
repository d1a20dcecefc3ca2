#pragma once
// A recorded dataset (a posed TUM RGB-D folder, as cellplan-record writes) as a ROS 1 bag
// (bag_writer.h): the depth in millimetres or metres, readings outside the camera's depth range left out
// (as a Kinect driver reports none there), the poses as tf, the joint angles as /joint_states.
#include <filesystem>

#include "recorder/bag_writer.h"

namespace cellplan::recorder {

// Throws InputError for a dataset that is not posed or whose frames fail to read, and for a bag
// destination that BagWriter refuses; the destination is then as it was.
void writeRecordingBag(const std::filesystem::path& recording, const std::filesystem::path& bag,
                       BagDepth depth = BagDepth::Millimetres);

}  // namespace cellplan::recorder
