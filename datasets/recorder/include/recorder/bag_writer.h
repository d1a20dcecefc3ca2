#pragma once
// A recording as a ROS 1 bag, as a Kinect driver and the robot's bridge record it:
//   /camera/depth/image_raw    sensor_msgs/Image, 16UC1 in mm (0 = no reading), as a Kinect's
//                              driver records it, or (BagDepth::Metres) 32FC1 in m (NaN = no
//                              reading); frame camera_depth_optical_frame (x right, y down, z forward)
//   /camera/depth/camera_info  sensor_msgs/CameraInfo (K, P; no distortion), with each image
//   /tf_static                 camera_link -> camera_depth_optical_frame (the optical rotation)
//   /tf                        WAIST -> camera_link at each image's stamp (the camera moves)
//   /joint_states              sensor_msgs/JointState at each image's stamp, when there are joints
// Every message is recorded at its stamp. Written to a temporary sibling and renamed onto the
// destination by commit(); a writer destroyed before removes it, so a failed run leaves no half bag.
// No ROS type here: the writer (bag_writer.cpp) is C++17 behind this header.
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace cellplan::recorder {

struct BagCamera {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

// 16UC1 rounds the depth to millimetres; 32FC1 keeps it as it was measured.
enum class BagDepth { Millimetres, Metres };

struct BagFrame {
  double timestamp = 0.0;               // s, increasing
  Eigen::Isometry3d T_waist_camera;     // the optical frame's pose in WAIST
  std::vector<float> depth;             // m, row-major, the camera's size; 0 = no reading
  std::vector<double> joint_positions;  // in the writer's joint_names order (none: no /joint_states)
};

class BagWriter {
 public:
  // Throws InputError when the destination is a folder or does not end in .bag.
  BagWriter(std::filesystem::path destination, BagCamera camera, std::vector<std::string> joint_names, BagDepth depth);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // Throws InputError for a frame of another size, joints or an earlier timestamp.
  void addFrame(const BagFrame& frame);
  // Closes the bag and puts it in place of the destination.
  void commit();

 private:
  struct Bag;
  std::filesystem::path destination_;
  std::filesystem::path staging_;
  BagCamera camera_;
  std::vector<std::string> joint_names_;
  BagDepth depth_;
  std::unique_ptr<Bag> bag_;
  double last_timestamp_ = -1.0;
  bool committed_ = false;
};

}  // namespace cellplan::recorder
