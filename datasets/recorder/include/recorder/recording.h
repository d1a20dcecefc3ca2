#pragma once
// A recording: the cell of a scene.json (its obstacle meshes), the objects in it and the robot's
// links, seen by a Kinect v1 along a hand-held sweep, written as a dataset folder with its ground
// truth and the robot's joint angles (joint_states.txt, perception/joint_states.h).

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "recorder/camera_path.h"
#include "recorder/ground_truth.h"
#include "recorder/kinect_model.h"

namespace cellplan::recorder {

// The robot standing in the cell: its links' collision shapes are rendered where its named pose
// puts them (its WAIST at the world's origin), as a real recording shows the robot's arms.
struct RobotInCell {
  std::filesystem::path description;  // .robot.json or URDF
  std::string pose = "initial";       // a named pose of the robot, held through the recording
};

struct RecordingRequest {
  std::filesystem::path scene;  // scene.json of the cell
  std::vector<ObjectPlacement> objects;
  std::optional<RobotInCell> robot;  // none: the cell alone, no joint_states.txt
  // The room's floor at this height in WAIST (a 6 x 6 m slab under the cell), so that the rays
  // past the table's edges come back as a real room's do and show the space they crossed empty;
  // none: a ray that misses the cell has no reading.
  std::optional<double> floor;
  std::filesystem::path output;  // the dataset folder, replaced as a whole
  SweepRequest sweep;
  KinectModel sensor;
  std::uint64_t seed = 1;        // the same seed gives the same bytes
  double frame_rate = 30.0;      // Hz
  double first_timestamp = 1.0;  // s
};

// Renders and writes the dataset, one progress line per frame. Throws InputError naming the file
// or setting at fault, before anything is rendered; the output folder is then as it was.
void record(const RecordingRequest& request, std::ostream& progress);

}  // namespace cellplan::recorder
