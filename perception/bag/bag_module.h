#pragma once
// The bag module's interface: what perception's bag reader (perception/src/bag_dataset.cpp, C++20)
// asks of the code that speaks ROS (bag_module.cpp, C++17, a module of its own loaded with dlopen
// on first use). No ROS type and nothing past C++17 here: both sides include it. The module reads
// and checks what only ROS can read (the bag's records, the messages, the tf tree); the reader
// checks the values against the project's rules (poses, intrinsics, joint states) and builds the
// Dataset. Errors cross as geometry::InputError with the reason.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace cellplan::perception::bag {

struct ListRequest {
  std::string depth_topic;  // empty: the one depth image topic
  std::string info_topic;   // empty: the one camera_info topic, or the depth topic's sibling
  std::string base_frame = "WAIST";
};

struct CameraInfo {
  int width = 0;
  int height = 0;
  std::array<double, 9> K{};  // row-major
};

struct Image {
  double stamp = 0.0;  // header stamp, s
  std::int64_t recorded_ns = 0;
  std::string frame_id;
  // T_base_image, as translation and quaternion (x, y, z, w); absent when tf has none at the stamp.
  std::optional<std::array<double, 7>> pose;
};

struct JointStateMessage {
  double stamp = 0.0;
  std::vector<double> positions;  // in ListResult::joint_names' order
};

struct ListResult {
  std::string depth_topic;
  std::string info_topic;
  std::string encoding;          // "16UC1" or "32FC1"
  double units_per_metre = 0.0;  // of the pixels readDepth returns
  CameraInfo camera;
  std::vector<Image> images;  // in the bag's order
  std::string joint_topic;    // empty when the bag has none
  std::vector<std::string> joint_names;
  std::vector<JointStateMessage> joint_states;
};

struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint16_t> pixels;  // row-major, ListResult::units_per_metre; 0 = no reading
};

// The module's one export, a table of its functions.
struct Module {
  int version;
  ListResult (*list)(const std::string& file, const ListRequest& request);
  // The image on `topic` recorded at `recorded_ns`, in the units list() gave for the topic.
  DepthImage (*readDepth)(const std::string& file, const std::string& topic, std::int64_t recorded_ns);
};
constexpr int kModuleVersion = 1;

}  // namespace cellplan::perception::bag

// The symbol perception looks up: returns the module's table.
extern "C" const cellplan::perception::bag::Module* cellplan_bag_module();
