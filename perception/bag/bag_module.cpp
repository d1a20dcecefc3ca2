// The bag module: reads a ROS 1 bag's depth images, camera_info, tf and joint states with
// rosbag_storage (no ROS master) and tf2's BufferCore. C++17 and a module of its own
// (bag_module.h says why); loaded by perception's bag reader with dlopen.
#include "bag_module.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <boost/make_shared.hpp>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>

#include "bag_structure.h"
#include "geometry/errors.h"
#include "message_layout.h"

namespace cellplan::perception::bag {
namespace {

using geometry::InputError;
using Topics = std::map<std::string, std::string>;  // topic -> message type

constexpr const char* kImageType = "sensor_msgs/Image";
constexpr const char* kInfoType = "sensor_msgs/CameraInfo";
constexpr const char* kJointStateType = "sensor_msgs/JointState";
constexpr const char* kTfType = "tf2_msgs/TFMessage";
// 32FC1 metres are handed over at the TUM scale: 0.2 mm steps (a Kinect's own are millimetres or
// coarser) up to 13.1 m (a Kinect reads to 10 m at most); a reading beyond is taken as none.
constexpr double kFloatDepthUnitsPerMetre = 5000.0;
constexpr double kMillimetres = 1000.0;

// ROS 1 bags, format 2.0, begin with this line (rosbag's Bag::readVersion).
constexpr char kBagMagic[] = "#ROSBAG V2.0\n";

void openBag(rosbag::Bag& bag, const std::string& file) {
  char head[sizeof kBagMagic - 1] = {};
  std::ifstream(file, std::ios::binary).read(head, sizeof head);
  if (std::string(head, sizeof head) != kBagMagic)
    throw InputError(file + ": not a ROS bag (it does not begin with #ROSBAG V2.0)");
  checkBagStructure(file);  // before rosbag_storage trusts its offsets (bag_structure.h)
  try {
    bag.open(file, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    throw InputError(
        file + ": the bag has no index: it is truncated or its recording was cut off (rosbag reindex repairs one)");
  } catch (const std::exception& e) {
    throw InputError(file + ": a truncated or corrupt ROS bag (" + std::string(e.what()) + ")");
  }
}

Topics topicsOf(const rosbag::Bag& bag) {
  Topics topics;
  rosbag::View view(bag);
  for (const rosbag::ConnectionInfo* c : view.getConnections()) topics[c->topic] = c->datatype;
  return topics;
}

std::vector<std::string> ofType(const Topics& topics, const std::string& type) {
  std::vector<std::string> out;
  for (const auto& [topic, t] : topics)
    if (t == type) out.push_back(topic);
  return out;
}

std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& i : items) s += (s.empty() ? "" : ", ") + i;
  return s.empty() ? "none" : s;
}

std::string listing(const Topics& topics) {
  std::vector<std::string> items;
  for (const auto& [topic, type] : topics) items.push_back(topic + " (" + type + ")");
  return joined(items);
}

// The message, deserialised from its bytes once their lengths are checked (message_layout.h
// says why roscpp's deserialiser must not see a corrupt count): the bytes checked are the bytes read.
template <typename Message>
boost::shared_ptr<Message> instantiate(const rosbag::MessageInstance& m, const std::string& where) {
  if (!m.isType<Message>())
    throw InputError(where + ": a message of type " + m.getDataType() + " where another was expected");
  static const MessageLayout layout(ros::message_traits::datatype<Message>(),
                                    ros::message_traits::definition<Message>());
  std::vector<std::uint8_t> bytes(m.size());
  ros::serialization::OStream out(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  m.write(out);
  if (const std::string why = layout.check(bytes.data(), bytes.size()); !why.empty())
    throw InputError(where + ": a corrupt " + m.getDataType() + " message (" + why + ")");
  auto message = boost::make_shared<Message>();
  ros::serialization::IStream in(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::deserialize(in, *message);
  return message;
}

bool isDepthEncoding(const std::string& encoding) { return encoding == "16UC1" || encoding == "32FC1"; }

std::string firstEncoding(const rosbag::Bag& bag, const std::string& topic) {
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  for (const rosbag::MessageInstance& m : view) return instantiate<sensor_msgs::Image>(m, topic)->encoding;
  return "";
}

std::string chooseDepthTopic(const rosbag::Bag& bag, const Topics& topics, const std::string& requested) {
  const std::vector<std::string> images = ofType(topics, kImageType);
  if (!requested.empty()) {
    if (std::find(images.begin(), images.end(), requested) == images.end())
      throw InputError("--depth-topic " + requested +
                       ": not a sensor_msgs/Image topic of the bag (its image topics: " + joined(images) + ")");
    return requested;
  }
  if (images.empty())
    throw InputError("no depth image topic (sensor_msgs/Image) in the bag; its topics: " + listing(topics));
  std::vector<std::string> depth, others;
  for (const std::string& topic : images) {
    const std::string encoding = firstEncoding(bag, topic);
    (isDepthEncoding(encoding) ? depth : others).push_back(topic + " (" + encoding + ")");
  }
  if (depth.empty())
    throw InputError("no depth image topic: the image topics " + joined(others) +
                     " have no depth encoding (16UC1 in mm or 32FC1 in m)");
  if (depth.size() > 1)
    throw InputError("several depth image topics: " + joined(depth) + "; choose one with --depth-topic");
  return depth.front().substr(0, depth.front().rfind(" ("));
}

std::string chooseInfoTopic(const Topics& topics, const std::string& depth_topic, const std::string& requested) {
  const std::vector<std::string> infos = ofType(topics, kInfoType);
  const auto has = [&](const std::string& t) { return std::find(infos.begin(), infos.end(), t) != infos.end(); };
  if (!requested.empty()) {
    if (!has(requested))
      throw InputError("--info-topic " + requested +
                       ": not a sensor_msgs/CameraInfo topic of the bag (its camera_info topics: " + joined(infos) +
                       ")");
    return requested;
  }
  if (infos.size() == 1) return infos.front();
  // image_transport's convention: an image's camera_info is its sibling.
  const std::string sibling = depth_topic.substr(0, depth_topic.rfind('/')) + "/camera_info";
  if (has(sibling)) return sibling;
  if (infos.empty())
    throw InputError("no camera_info (sensor_msgs/CameraInfo) topic in the bag for " + depth_topic +
                     "; its topics: " + listing(topics));
  throw InputError("several camera_info topics: " + joined(infos) + ", none beside " + depth_topic +
                   "; choose one with --info-topic");
}

CameraInfo cameraInfoOf(const rosbag::Bag& bag, const std::string& topic) {
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  for (const rosbag::MessageInstance& m : view) {
    const auto info = instantiate<sensor_msgs::CameraInfo>(m, topic);
    CameraInfo c;
    c.width = static_cast<int>(std::min<std::uint32_t>(info->width, 1u << 30));
    c.height = static_cast<int>(std::min<std::uint32_t>(info->height, 1u << 30));
    std::copy(info->K.begin(), info->K.end(), c.K.begin());
    return c;
  }
  throw InputError(topic + ": no camera_info message");
}

// The tf tree of the whole bag: every transform of /tf and /tf_static, kept for the bag's length.
std::unique_ptr<tf2::BufferCore> tfTree(const rosbag::Bag& bag, const Topics& topics) {
  rosbag::View all(bag);
  const double length = (all.getEndTime() - all.getBeginTime()).toSec();
  auto tree = std::make_unique<tf2::BufferCore>(ros::Duration(length + 10.0));
  std::vector<std::string> tf_topics;
  for (const char* topic : {"/tf", "/tf_static"}) {
    const auto it = topics.find(topic);
    if (it == topics.end()) continue;
    if (it->second != kTfType) throw InputError(std::string(topic) + ": of type " + it->second + ", not " + kTfType);
    tf_topics.push_back(topic);
  }
  if (tf_topics.empty()) return tree;
  rosbag::View view(bag, rosbag::TopicQuery(tf_topics));
  for (const rosbag::MessageInstance& m : view) {
    const bool is_static = m.getTopic() == "/tf_static";
    const auto message = instantiate<tf2_msgs::TFMessage>(m, m.getTopic());
    for (const geometry_msgs::TransformStamped& t : message->transforms)
      tree->setTransform(t, "bag", is_static);  // a malformed transform is refused by tf2 (and logged)
  }
  return tree;
}

std::optional<std::array<double, 7>> poseAt(const tf2::BufferCore& tree, const std::string& base,
                                            const sensor_msgs::Image& image, const std::string& where) {
  geometry_msgs::TransformStamped t;
  try {
    t = tree.lookupTransform(base, image.header.frame_id, image.header.stamp);
  } catch (const tf2::ExtrapolationException&) {
    return std::nullopt;  // tf does not cover this stamp: the frame is skipped
  } catch (const tf2::TransformException& e) {
    throw InputError(where + ": no tf path from '" + image.header.frame_id + "' to " + base +
                     " in /tf and /tf_static (" + e.what() + ")");
  }
  const auto& p = t.transform.translation;
  const auto& q = t.transform.rotation;
  return std::array<double, 7>{p.x, p.y, p.z, q.x, q.y, q.z, q.w};
}

// The image's depth in the units ListResult gives for its encoding; refuses an unknown encoding,
// a size other than the camera's and data shorter than the header says.
DepthImage decode(const sensor_msgs::Image& image, const CameraInfo& camera, const std::string& where) {
  if (!isDepthEncoding(image.encoding))
    throw InputError(where + ": encoding '" + image.encoding + "' is not a depth encoding (16UC1 in mm or 32FC1 in m)");
  if (static_cast<long>(image.width) != camera.width || static_cast<long>(image.height) != camera.height)
    throw InputError(where + ": the image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                     " but its camera_info says " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
  const bool is_float = image.encoding == "32FC1";
  const std::size_t bytes = is_float ? 4 : 2;
  if (image.step < image.width * bytes || image.data.size() < std::size_t(image.step) * image.height)
    throw InputError(where + ": " + std::to_string(image.data.size()) + " bytes of data, step " +
                     std::to_string(image.step) + ", too short for " + std::to_string(image.width) + "x" +
                     std::to_string(image.height) + " " + image.encoding);
  const bool swap = image.is_bigendian != (__BYTE_ORDER__ == __ORDER_BIG_ENDIAN__);
  DepthImage out{camera.width, camera.height, std::vector<std::uint16_t>(std::size_t(camera.width) * camera.height)};
  for (std::size_t r = 0; r < image.height; ++r) {
    const std::uint8_t* row = image.data.data() + r * image.step;
    for (std::size_t c = 0; c < image.width; ++c) {
      std::uint8_t b[4];
      std::memcpy(b, row + c * bytes, bytes);
      if (swap) std::reverse(b, b + bytes);
      std::uint16_t& pixel = out.pixels[r * image.width + c];
      if (!is_float) {
        std::memcpy(&pixel, b, 2);
        continue;
      }
      float metres;
      std::memcpy(&metres, b, 4);
      const double units = std::round(double(metres) * kFloatDepthUnitsPerMetre);
      pixel = std::isfinite(units) && units > 0 && units <= 65535 ? static_cast<std::uint16_t>(units) : 0;
    }
  }
  return out;
}

std::string jointTopicOf(const Topics& topics) {
  const auto it = topics.find("/joint_states");
  if (it != topics.end() && it->second == kJointStateType) return it->first;
  const std::vector<std::string> joints = ofType(topics, kJointStateType);
  if (joints.size() > 1)
    throw InputError("several sensor_msgs/JointState topics and none is /joint_states: " + joined(joints));
  return joints.empty() ? "" : joints.front();
}

void readJointStates(const rosbag::Bag& bag, ListResult& out) {
  rosbag::View view(bag, rosbag::TopicQuery(out.joint_topic));
  std::size_t n = 0;
  for (const rosbag::MessageInstance& m : view) {
    const std::string where = out.joint_topic + " message " + std::to_string(++n);
    const auto js = instantiate<sensor_msgs::JointState>(m, where);
    if (js->position.size() != js->name.size())
      throw InputError(where + ": " + std::to_string(js->name.size()) + " names but " +
                       std::to_string(js->position.size()) + " positions");
    if (out.joint_names.empty()) out.joint_names = js->name;
    JointStateMessage sample{js->header.stamp.toSec(), std::vector<double>(out.joint_names.size())};
    if (js->name.size() != out.joint_names.size())
      throw InputError(where + ": names " + std::to_string(js->name.size()) + " joints, the first message " +
                       std::to_string(out.joint_names.size()) + ": every message must name the same joints");
    for (std::size_t i = 0; i < js->name.size(); ++i) {
      const auto at = std::find(out.joint_names.begin(), out.joint_names.end(), js->name[i]);
      if (at == out.joint_names.end())
        throw InputError(where + ": joint '" + js->name[i] +
                         "' is not in the first message: every message must name the same joints");
      sample.positions[at - out.joint_names.begin()] = js->position[i];
    }
    out.joint_states.push_back(std::move(sample));
  }
}

ListResult list(const std::string& file, const ListRequest& request) {
  rosbag::Bag bag;
  openBag(bag, file);
  const Topics topics = topicsOf(bag);
  ListResult out;
  out.depth_topic = chooseDepthTopic(bag, topics, request.depth_topic);
  out.info_topic = chooseInfoTopic(topics, out.depth_topic, request.info_topic);
  out.camera = cameraInfoOf(bag, out.info_topic);
  const std::unique_ptr<tf2::BufferCore> tree = tfTree(bag, topics);
  rosbag::View view(bag, rosbag::TopicQuery(out.depth_topic));
  for (const rosbag::MessageInstance& m : view) {
    const std::string where = out.depth_topic + " image " + std::to_string(out.images.size() + 1);
    const auto image = instantiate<sensor_msgs::Image>(m, where);
    decode(*image, out.camera, where);
    if (out.encoding.empty()) out.encoding = image->encoding;
    if (image->encoding != out.encoding)
      throw InputError(where + ": encoding " + image->encoding + " after " + out.encoding + " (one encoding a topic)");
    out.images.push_back({image->header.stamp.toSec(), static_cast<std::int64_t>(m.getTime().toNSec()),
                          image->header.frame_id, poseAt(*tree, request.base_frame, *image, where)});
  }
  out.units_per_metre = out.encoding == "32FC1" ? kFloatDepthUnitsPerMetre : kMillimetres;
  out.joint_topic = jointTopicOf(topics);
  if (!out.joint_topic.empty()) readJointStates(bag, out);
  return out;
}

DepthImage readDepth(const std::string& file, const std::string& topic, std::int64_t recorded_ns) {
  rosbag::Bag bag;
  openBag(bag, file);
  const ros::Time t = ros::Time().fromNSec(static_cast<std::uint64_t>(recorded_ns));
  rosbag::View view(bag, rosbag::TopicQuery(topic), t, t);
  for (const rosbag::MessageInstance& m : view) {
    const std::string where = topic + " image at " + std::to_string(t.toSec());
    const auto image = instantiate<sensor_msgs::Image>(m, where);
    CameraInfo size{static_cast<int>(image->width), static_cast<int>(image->height), {}};
    return decode(*image, size, where);
  }
  throw InputError(topic + ": no image recorded at " + std::to_string(t.toSec()) + " s");
}

// Every failure of a bag's reading is the bag's (a corrupt record, a message that does not
// deserialise): InputError with the file named, whatever rosbag threw.
template <typename F>
auto guarded(const std::string& file, F f) {
  try {
    return f();
  } catch (const InputError& e) {
    const std::string what = e.what();
    throw InputError(what.rfind(file, 0) == 0 ? what : file + ": " + what);
  } catch (const std::exception& e) {
    throw InputError(file + ": cannot read the bag (" + std::string(e.what()) + ")");
  }
}

const Module kModule{
    kModuleVersion,
    [](const std::string& file, const ListRequest& request) {
      return guarded(file, [&] { return list(file, request); });
    },
    [](const std::string& file, const std::string& topic, std::int64_t recorded_ns) {
      return guarded(file, [&] { return readDepth(file, topic, recorded_ns); });
    },
};

}  // namespace
}  // namespace cellplan::perception::bag

extern "C" const cellplan::perception::bag::Module* cellplan_bag_module() {
  return &cellplan::perception::bag::kModule;
}
