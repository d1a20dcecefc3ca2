#pragma once
// Recorded depth datasets: what is in one (frames, their camera poses, the camera) and reading a
// frame as a cloud. Layouts: a TUM RGB-D folder (depth.txt, depth/*.png, optional groundtruth.txt,
// camera.yaml, optional joint_states.txt: joint_states.h), a PCD file, a folder of PCD files
// (optional poses.txt), a lone 16-bit depth PNG, a ROS 1 bag. Each layout has its
// reader (dataset_reader.h, which says what each reads); openDataset and readFrame go through them.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "geometry/image.h"
#include "geometry/pose.h"
#include "perception/camera.h"
#include "perception/joint_states.h"
#include "perception/point_cloud.h"

namespace cellplan::perception {

enum class DatasetLayout { Tum, PcdFile, PcdFolder, DepthPng, Bag };
std::string toString(DatasetLayout layout);

class DatasetReader;

struct DepthFrame {
  std::filesystem::path file;
  double timestamp = 0.0;
  // T_waist_camera of this frame; absent when the dataset gives no pose (a lone cloud).
  std::optional<geometry::Pose> camera_pose;
  // The robot's joint angles when it was taken: the index of the sample nearest it in
  // Dataset::joint_states; absent when the dataset has none.
  std::optional<std::size_t> joint_state = std::nullopt;
  // Where in `file` the frame is when the file holds many (a bag: the image's topic and the time
  // it was recorded, ns since the epoch); empty for a file per frame.
  std::string topic = {};
  std::int64_t recorded_ns = 0;
};

struct Dataset {
  std::filesystem::path source;
  DatasetLayout layout = DatasetLayout::Tum;
  std::optional<CameraCalibration> camera;  // TUM and PNG always; PCD when a camera.yaml is given
  std::vector<DepthFrame> frames;
  std::optional<JointStates> joint_states = std::nullopt;  // TUM: joint_states.txt; bag: /joint_states
  // Frames the recording holds but the dataset leaves out (a bag's images without a camera pose).
  std::size_t frames_skipped = 0;
  std::vector<std::string> notes = {};    // what the reader left out and why, for the user
  const DatasetReader* reader = nullptr;  // the layout's reader, which reads its frames
  bool posed() const;                     // every frame has a pose in WAIST
};

struct DatasetOptions {
  std::optional<std::filesystem::path> camera_file;  // overrides the dataset's own camera.yaml
  std::optional<CameraIntrinsics> intrinsics;        // for a lone depth PNG
  std::string depth_topic;  // a bag's depth image topic; empty: the one sensor_msgs/Image topic of depth
  std::string info_topic;   // a bag's sensor_msgs/CameraInfo topic; empty: the one, or the depth topic's sibling
};

// Reads the dataset's listing and calibration and checks them (files there, timestamps in order,
// poses finite with unit quaternions, a joint state within kMaxJointStateOffset of every frame; a
// bag's refusals are in dataset_reader.h). Throws InputError naming the file and the problem.
Dataset openDataset(const std::filesystem::path& input, const DatasetOptions& options = {});

// One frame in its camera's frame, organised where the file is (depth images always are).
// Throws InputError for an unreadable, corrupt, truncated, 8-bit, colour or larger than 8192 a
// side PNG, a size that does not match the intrinsics, a PCD whose header or data fail
// readPcdFile (perception/src/pcd_file.h: sizes, POINTS = WIDTH x HEIGHT <= 50 M, data
// length, a finite VIEWPOINT with a unit quaternion), a point more than 100 m out, or a frame
// with no valid depth, a bag image that is no longer there. NaN points are missing readings
// (organised clouds); so are infinite ones.
PointCloud readFrame(const Dataset& dataset, std::size_t index);

// A depth image's raw units, as readFrame reads it: a 16-bit grey PNG of 1 to kMaxImageSide
// pixels a side. Throws InputError for an unreadable, corrupt, truncated, 8-bit, colour or larger
// PNG, naming the file and the problem.
geometry::Image<std::uint16_t> readDepthImage(const std::filesystem::path& file);

}  // namespace cellplan::perception
