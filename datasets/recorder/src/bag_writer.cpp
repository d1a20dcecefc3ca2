// Writing a recording as a ROS 1 bag with rosbag_storage (recorder/bag_writer.h). C++17: ROS 1's
// message headers do not compile as C++20.
#include "recorder/bag_writer.h"

#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "geometry/errors.h"
#include "tf_message.h"

namespace cellplan::recorder {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDepthTopic = "/camera/depth/image_raw";
constexpr const char* kInfoTopic = "/camera/depth/camera_info";
constexpr const char* kOpticalFrame = "camera_depth_optical_frame";
constexpr const char* kCameraLink = "camera_link";
constexpr const char* kBaseFrame = "WAIST";

// camera_link (x forward, y left, z up) to the optical frame (x right, y down, z forward), as
// the openni and freenect drivers publish it.
Eigen::Isometry3d linkToOptical() {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  return T;
}

sensor_msgs::CameraInfo cameraInfo(const BagCamera& c, const ros::Time& stamp) {
  sensor_msgs::CameraInfo info;
  info.header.stamp = stamp;
  info.header.frame_id = kOpticalFrame;
  info.width = c.width;
  info.height = c.height;
  info.distortion_model = "plumb_bob";
  info.D.assign(5, 0.0);
  info.K = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0};
  return info;
}

}  // namespace

geometry_msgs::TransformStamped transformMessage(const std::string& parent, const std::string& child,
                                                 const ros::Time& stamp, const Eigen::Isometry3d& T_parent_child) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = T_parent_child.translation().x();
  t.transform.translation.y = T_parent_child.translation().y();
  t.transform.translation.z = T_parent_child.translation().z();
  const Eigen::Quaterniond q(T_parent_child.linear());
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  return t;
}

struct BagWriter::Bag {
  rosbag::Bag bag;
};

BagWriter::BagWriter(fs::path destination, BagCamera camera, std::vector<std::string> joint_names, BagDepth depth)
    : destination_(std::move(destination)), camera_(camera), joint_names_(std::move(joint_names)), depth_(depth) {
  std::error_code ec;
  if (destination_.extension() != ".bag")
    throw geometry::InputError(destination_.string() + ": a bag's name ends in .bag");
  if (fs::is_directory(destination_, ec))
    throw geometry::InputError(destination_.string() + ": is a folder, not a bag file");
  staging_ = destination_.parent_path() / (destination_.filename().string() + ".tmp");
  bag_ = std::make_unique<Bag>();
  try {
    bag_->bag.open(staging_.string(), rosbag::bagmode::Write);
  } catch (const rosbag::BagException& e) {
    throw geometry::InputError(staging_.string() + ": cannot write the bag: " + e.what());
  }
}

BagWriter::~BagWriter() {
  if (committed_) return;
  bag_.reset();
  std::error_code ignored;
  fs::remove(staging_, ignored);
}

void BagWriter::addFrame(const BagFrame& frame) {
  if (frame.depth.size() != std::size_t(camera_.width) * camera_.height)
    throw geometry::InputError("bag frame at " + std::to_string(frame.timestamp) +
                               " s: " + std::to_string(frame.depth.size()) + " pixels for a " +
                               std::to_string(camera_.width) + "x" + std::to_string(camera_.height) + " camera");
  if (frame.joint_positions.size() != joint_names_.size())
    throw geometry::InputError("bag frame at " + std::to_string(frame.timestamp) +
                               " s: " + std::to_string(frame.joint_positions.size()) + " joint positions for " +
                               std::to_string(joint_names_.size()) + " joints");
  if (!(frame.timestamp > last_timestamp_) || !(frame.timestamp > 0))
    throw geometry::InputError("bag frame at " + std::to_string(frame.timestamp) +
                               " s: not positive and later than the last");
  const ros::Time stamp(frame.timestamp);
  if (last_timestamp_ < 0) {
    tf2_msgs::TFMessage fixed;
    fixed.transforms.push_back(transformMessage(kCameraLink, kOpticalFrame, stamp, linkToOptical()));
    bag_->bag.write("/tf_static", stamp, fixed);
  }
  last_timestamp_ = frame.timestamp;

  tf2_msgs::TFMessage moving;
  moving.transforms.push_back(
      transformMessage(kBaseFrame, kCameraLink, stamp, frame.T_waist_camera * linkToOptical().inverse()));
  bag_->bag.write("/tf", stamp, moving);
  if (!joint_names_.empty()) {
    sensor_msgs::JointState joints;
    joints.header.stamp = stamp;
    joints.name = joint_names_;
    joints.position = frame.joint_positions;
    bag_->bag.write("/joint_states", stamp, joints);
  }
  sensor_msgs::Image image;
  image.header.stamp = stamp;
  image.header.frame_id = kOpticalFrame;
  image.width = camera_.width;
  image.height = camera_.height;
  image.is_bigendian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;
  if (depth_ == BagDepth::Millimetres) {
    std::vector<std::uint16_t> mm(frame.depth.size());
    for (std::size_t i = 0; i < mm.size(); ++i) {
      const float m = frame.depth[i];
      mm[i] = m > 0 && m * 1000.0f < 65535.5f ? static_cast<std::uint16_t>(std::lround(m * 1000.0)) : 0;
    }
    image.encoding = "16UC1";
    image.step = camera_.width * 2;
    image.data.resize(mm.size() * 2);
    std::memcpy(image.data.data(), mm.data(), image.data.size());
  } else {
    std::vector<float> m(frame.depth);
    for (float& v : m)
      if (!(v > 0)) v = std::numeric_limits<float>::quiet_NaN();
    image.encoding = "32FC1";
    image.step = camera_.width * 4;
    image.data.resize(m.size() * 4);
    std::memcpy(image.data.data(), m.data(), image.data.size());
  }
  bag_->bag.write(kInfoTopic, stamp, cameraInfo(camera_, stamp));
  bag_->bag.write(kDepthTopic, stamp, image);
}

void BagWriter::commit() {
  if (last_timestamp_ < 0) throw geometry::InputError(destination_.string() + ": a bag needs at least one frame");
  bag_->bag.close();
  std::error_code ec;
  fs::rename(staging_, destination_, ec);
  if (ec) throw geometry::InputError(destination_.string() + ": cannot put the bag in place: " + ec.message());
  committed_ = true;
}

}  // namespace cellplan::recorder
