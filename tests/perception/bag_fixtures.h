#pragma once
// Bags written message by message, for the tests of perception's bag reader: each test writes
// the faults it needs (no depth topic, an unknown encoding, tf without WAIST, ...). C++17 (ROS 1)
// behind this header, which names no ROS type.
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace cellplan::test {

class FixtureBag {
 public:
  // compression: the chunks' ("none", "bz2" or "lz4", as `rosbag record` writes them).
  explicit FixtureBag(const std::filesystem::path& file, const std::string& compression = "none");
  ~FixtureBag();
  // An image of a flat wall `metres` in front of the camera, every pixel ("16UC1": mm, "32FC1": m,
  // anything else: bytes of 3 channels).
  void image(const std::string& topic, const std::string& encoding, double stamp, const std::string& frame_id,
             double metres, int width = 64, int height = 48);
  void cameraInfo(const std::string& topic, double stamp, int width = 64, int height = 48, double focal = 50.0);
  void transform(const std::string& parent, const std::string& child, double stamp, const Eigen::Isometry3d& T,
                 bool is_static);
  void jointState(double stamp, const std::vector<std::string>& names, const std::vector<double>& positions);
  void close();

 private:
  struct Bag;
  std::unique_ptr<Bag> bag_;
};

}  // namespace cellplan::test
