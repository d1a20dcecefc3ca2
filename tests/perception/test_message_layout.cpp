// The bag reader's check of a serialised message's lengths (perception/bag/message_layout.h):
// messages serialised by roscpp pass it, and each corrupt length, a message cut short and bytes
// left over are refused with the field named. C++17 (ROS 1's headers).
#include <gtest/gtest.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>

#include <cstring>

#include "bag/message_layout.h"

namespace cellplan::perception::bag {
namespace {

template <typename Message>
std::vector<std::uint8_t> serialised(const Message& m) {
  std::vector<std::uint8_t> bytes(ros::serialization::serializationLength(m));
  ros::serialization::OStream out(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::serialize(out, m);
  return bytes;
}

template <typename Message>
MessageLayout layoutOf() {
  return MessageLayout(ros::message_traits::datatype<Message>(), ros::message_traits::definition<Message>());
}

void setCount(std::vector<std::uint8_t>& bytes, std::size_t at, std::uint32_t n) { std::memcpy(&bytes[at], &n, 4); }

sensor_msgs::JointState jointState() {
  sensor_msgs::JointState js;
  js.header.frame_id = "WAIST";
  js.name = {"CHEST_JOINT0", "HEAD_JOINT0"};
  js.position = {0.1, -0.2};
  js.velocity = {0.0, 0.0};
  return js;
}

// Where the JointState's arrays begin: seq, stamp, frame_id, then the name array.
constexpr std::size_t kNamesAt = 4 + 8 + 4 + 5;
constexpr std::size_t kPositionsAt = kNamesAt + 4 + (4 + 12) + (4 + 11);

TEST(MessageLayout, TakesMessagesAsRoscppSerialisesThem) {
  const sensor_msgs::JointState js = jointState();
  EXPECT_EQ(layoutOf<sensor_msgs::JointState>().check(serialised(js).data(), serialised(js).size()), "");

  sensor_msgs::CameraInfo info;
  info.distortion_model = "plumb_bob";
  info.D = {0.1, 0.0, 0.0, 0.0, 0.0};
  const auto info_bytes = serialised(info);
  EXPECT_EQ(layoutOf<sensor_msgs::CameraInfo>().check(info_bytes.data(), info_bytes.size()), "");

  sensor_msgs::Image image;
  image.encoding = "16UC1";
  image.width = 4;
  image.height = 3;
  image.step = 8;
  image.data.assign(24, 7);
  const auto image_bytes = serialised(image);
  EXPECT_EQ(layoutOf<sensor_msgs::Image>().check(image_bytes.data(), image_bytes.size()), "");

  tf2_msgs::TFMessage tf;
  tf.transforms.resize(3);
  tf.transforms[1].child_frame_id = "camera_link";
  tf.transforms[2].header.frame_id = "WAIST";
  const auto tf_bytes = serialised(tf);
  EXPECT_EQ(layoutOf<tf2_msgs::TFMessage>().check(tf_bytes.data(), tf_bytes.size()), "");
}

TEST(MessageLayout, RefusesACountTheBytesLeftCannotHold) {
  const MessageLayout layout = layoutOf<sensor_msgs::JointState>();
  auto bytes = serialised(jointState());
  ASSERT_EQ(bytes[kPositionsAt], 2);  // the position array's count, where the layout above says

  // A count whose 32-bit byte size wraps to 8 (roscpp's own product): the 64-bit check sees it.
  setCount(bytes, kPositionsAt, (1u << 29) + 1);
  EXPECT_NE(layout.check(bytes.data(), bytes.size()).find("position: 536870913 elements of 8 bytes"), std::string::npos)
      << layout.check(bytes.data(), bytes.size());

  bytes = serialised(jointState());
  setCount(bytes, kNamesAt, 0xffffffffu);  // strings: refused at the first one that does not fit
  EXPECT_NE(layout.check(bytes.data(), bytes.size()).find("name["), std::string::npos)
      << layout.check(bytes.data(), bytes.size());

  bytes = serialised(jointState());
  setCount(bytes, kNamesAt + 4, 1000);  // the first name's length
  EXPECT_NE(layout.check(bytes.data(), bytes.size()).find("name[0] needs 1000 bytes"), std::string::npos)
      << layout.check(bytes.data(), bytes.size());

  tf2_msgs::TFMessage tf;
  tf.transforms.resize(2);
  auto tf_bytes = serialised(tf);
  setCount(tf_bytes, 0, 3);
  EXPECT_NE(layoutOf<tf2_msgs::TFMessage>().check(tf_bytes.data(), tf_bytes.size()).find("transforms[2]"),
            std::string::npos);
}

TEST(MessageLayout, RefusesAMessageCutShortOrWithBytesLeftOver) {
  const MessageLayout layout = layoutOf<sensor_msgs::JointState>();
  auto bytes = serialised(jointState());
  EXPECT_NE(layout.check(bytes.data(), bytes.size() - 1).find("effort's length needs 4 bytes"), std::string::npos)
      << layout.check(bytes.data(), bytes.size() - 1);
  bytes.push_back(0);
  EXPECT_EQ(layout.check(bytes.data(), bytes.size()), "bytes left over after the message's last field: 1");
  EXPECT_NE(layout.check(bytes.data(), 0).find("header.seq needs 4 bytes, 0 are left"), std::string::npos);
}

}  // namespace
}  // namespace cellplan::perception::bag
