#include "bag_fixtures.h"

#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <cstring>

#include "tf_message.h"

namespace cellplan::test {

struct FixtureBag::Bag {
  rosbag::Bag bag;
};

FixtureBag::FixtureBag(const std::filesystem::path& file, const std::string& compression)
    : bag_(std::make_unique<Bag>()) {
  bag_->bag.open(file.string(), rosbag::bagmode::Write);
  if (compression == "bz2") bag_->bag.setCompression(rosbag::compression::BZ2);
  if (compression == "lz4") bag_->bag.setCompression(rosbag::compression::LZ4);
}

FixtureBag::~FixtureBag() = default;

void FixtureBag::image(const std::string& topic, const std::string& encoding, double stamp, const std::string& frame_id,
                       double metres, int width, int height) {
  sensor_msgs::Image m;
  m.header.stamp = ros::Time(stamp);
  m.header.frame_id = frame_id;
  m.width = width;
  m.height = height;
  m.encoding = encoding;
  const std::size_t n = std::size_t(width) * height;
  if (encoding == "16UC1") {
    const std::vector<std::uint16_t> mm(n, static_cast<std::uint16_t>(std::lround(metres * 1000)));
    m.step = width * 2;
    m.data.resize(n * 2);
    std::memcpy(m.data.data(), mm.data(), m.data.size());
  } else if (encoding == "32FC1") {
    const std::vector<float> m_(n, static_cast<float>(metres));
    m.step = width * 4;
    m.data.resize(n * 4);
    std::memcpy(m.data.data(), m_.data(), m.data.size());
  } else {
    m.step = width * 3;
    m.data.assign(n * 3, 128);
  }
  bag_->bag.write(topic, ros::Time(stamp), m);
}

void FixtureBag::cameraInfo(const std::string& topic, double stamp, int width, int height, double focal) {
  sensor_msgs::CameraInfo m;
  m.header.stamp = ros::Time(stamp);
  m.width = width;
  m.height = height;
  m.K = {focal, 0, (width - 1) / 2.0, 0, focal, (height - 1) / 2.0, 0, 0, 1};
  bag_->bag.write(topic, ros::Time(stamp), m);
}

void FixtureBag::transform(const std::string& parent, const std::string& child, double stamp,
                           const Eigen::Isometry3d& T, bool is_static) {
  tf2_msgs::TFMessage m;
  m.transforms.push_back(recorder::transformMessage(parent, child, ros::Time(stamp), T));
  bag_->bag.write(is_static ? "/tf_static" : "/tf", ros::Time(stamp), m);
}

void FixtureBag::jointState(double stamp, const std::vector<std::string>& names, const std::vector<double>& positions) {
  sensor_msgs::JointState m;
  m.header.stamp = ros::Time(stamp);
  m.name = names;
  m.position = positions;
  bag_->bag.write("/joint_states", ros::Time(stamp), m);
}

void FixtureBag::close() { bag_->bag.close(); }

}  // namespace cellplan::test
