#pragma once
// One reader per kind of dataset, behind one interface: whether a path is one, whether a folder
// browser offers it, opening it (its listing, calibration, camera poses and joint states) and
// reading a frame. openDataset picks the first reader that recognises the path; the console lists
// what the readers offer. The kinds, in the order they are asked:
//   tum         a TUM RGB-D folder (depth.txt; dataset.h)
//   pcd-folder  a folder of .pcd files (optional poses.txt, camera.yaml); offered in a listing
//               only with poses.txt (without, its files are separate recordings)
//   pcd         a .pcd file (pcd_file.h)
//   png         a 16-bit depth .png (its camera from --intrinsics or --camera)
//   bag         a ROS 1 bag (.bag), read without a ROS master:
//     - depth: a sensor_msgs/Image topic of encoding 16UC1 (mm; 0 = no reading) or 32FC1 (m; NaN,
//       inf and 0 = no reading); the one such topic, or DatasetOptions::depth_topic. Image topics
//       of other encodings (colour) are passed over; when only they are there, the encoding is
//       named in the refusal.
//     - camera: sensor_msgs/CameraInfo (K and the size; the depth is taken as rectified): the one
//       such topic, else the depth topic's sibling `camera_info`, or DatasetOptions::info_topic.
//     - camera pose: T_WAIST_image at each image's header stamp, looked up in the tf tree of /tf
//       and /tf_static (tf2_msgs/TFMessage); an image without one (tf does not cover its stamp) is
//       skipped and counted (Dataset::frames_skipped); no path from the image's frame to WAIST
//       at all is refused.
//     - joint angles: sensor_msgs/JointState on /joint_states (or the one topic of that type), every
//       message naming the same joints; the frames take the nearest sample as from
//       joint_states.txt (joint_states.h).
//   Refused with InputError and the reason: not a bag or a truncated one (no index), no depth
//   topic, several without a choice (they are listed), an unknown encoding, an image whose size
//   is not its camera_info's, no tf path to WAIST.
// The bag reader speaks ROS (C++17), in a module of its own loaded the first time a bag is opened,
// so that no command pays for ROS's libraries at start-up.
#include <filesystem>
#include <string>
#include <vector>

#include "perception/dataset.h"

namespace cellplan::perception {

class DatasetReader {
 public:
  virtual ~DatasetReader() = default;
  // The kind's short name, as listings give it: "tum", "pcd-folder", "pcd", "png", "bag".
  virtual std::string kind() const = 0;
  // Whether the path is of this kind, by its name and the files beside it, without reading it.
  virtual bool recognises(const std::filesystem::path& path) const = 0;
  // Whether a folder browser offers the path (one this reader recognises) as one recording.
  virtual bool offered(const std::filesystem::path& path) const { return recognises(path); }
  // Reads and checks the listing, calibration, poses and joint states; throws InputError.
  virtual Dataset open(const std::filesystem::path& path, const DatasetOptions& options) const = 0;
  // One frame in its camera's frame (readFrame in dataset.h says what is refused).
  virtual PointCloud readFrame(const Dataset& dataset, std::size_t index) const = 0;
};

// Every reader, in the order openDataset asks them.
const std::vector<const DatasetReader*>& datasetReaders();
// The reader that recognises the path, or nullptr.
const DatasetReader* datasetReaderFor(const std::filesystem::path& path);

}  // namespace cellplan::perception
