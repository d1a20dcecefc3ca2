// The bag reader (dataset_reader.h says what it reads): its ROS part is the bag module
// (perception/bag/bag_module.h), loaded with dlopen the first time a bag is opened, so that the
// commands that never see a bag do not load rosbag, tf2 and their libraries at start-up. Here, in
// C++20: the checks of the values against the project's rules, and the Dataset.
#include <sstream>

#include "../bag/bag_module.h"
#include "dataset_readers.h"
#include "frame_reader.h"
#include "geometry/errors.h"
#include "geometry/module_loader.h"
#include "perception/cloud_ops.h"

namespace cellplan::perception {
namespace {

namespace fs = std::filesystem;
using geometry::InputError;

// The module's table (geometry/module_loader.h: a missing or stale module is an installation
// fault, not the bag's, and a failed load is tried again on the next bag).
const bag::Module& bagModule() {
  return geometry::loadModule<bag::Module>(CELLPLAN_BAG_MODULE, "cellplan_bag_module", bag::kModuleVersion);
}

CameraIntrinsics intrinsicsOf(const bag::ListResult& bag, const std::string& where) {
  const bag::CameraInfo& c = bag.camera;
  CameraIntrinsics k;
  k.width = c.width, k.height = c.height;
  k.fx = c.K[0], k.cx = c.K[2], k.fy = c.K[4], k.cy = c.K[5];
  k.depth_scale = bag.units_per_metre;
  if (k.width < 1 || k.height < 1 || k.width > kMaxImageSide || k.height > kMaxImageSide)
    throw InputError(where + ": the camera is " + sizeText(k.width, k.height) + ", not 1 to " +
                     std::to_string(kMaxImageSide) + " pixels a side");
  for (double v : c.K)
    if (!std::isfinite(v)) throw InputError(where + ": K is not finite");
  if (!(k.fx > 0) || !(k.fy > 0))
    throw InputError(where + ": the focal lengths in K are not positive (an uncalibrated camera?)");
  if (std::abs(k.cx) > 2.0 * k.width || std::abs(k.cy) > 2.0 * k.height)
    throw InputError(where + ": the principal point in K is far outside the image");
  return k;
}

JointStates jointStatesOf(const fs::path& file, const bag::ListResult& bag) {
  JointStates states{file, bag.joint_names, {}};
  int n = 0;
  for (const bag::JointStateMessage& m : bag.joint_states) {
    ++n;
    const std::string where = file.string() + ": " + bag.joint_topic + " message " + std::to_string(n);
    for (double v : m.positions)
      if (!std::isfinite(v)) throw InputError(where + ": a position is not finite");
    if (!states.samples.empty() && m.stamp <= states.samples.back().timestamp)
      throw InputError(where + ": stamps not strictly increasing");
    states.samples.push_back({m.stamp, m.positions, n});
  }
  if (states.samples.empty()) throw InputError(file.string() + ": " + bag.joint_topic + " has no messages");
  return states;
}

class BagReader final : public DatasetReader {
 public:
  std::string kind() const override { return "bag"; }
  bool recognises(const fs::path& p) const override {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && p.extension() == ".bag";
  }

  Dataset open(const fs::path& p, const DatasetOptions& options) const override {
    // Its depth units come with the encoding, the camera with camera_info: no camera.yaml to mix in.
    if (options.camera_file)
      throw InputError(p.string() + ": a bag carries its camera (camera_info): --camera is for the other layouts");
    const bag::ListResult bag = bagModule().list(p.string(), {options.depth_topic, options.info_topic, "WAIST"});
    const std::string info = p.string() + ": " + bag.info_topic;
    Dataset d{p,
              DatasetLayout::Bag,
              CameraCalibration{intrinsicsOf(bag, info), std::nullopt, geometry::Pose::Identity()},
              {}};
    for (std::size_t i = 0; i < bag.images.size(); ++i) {
      const bag::Image& image = bag.images[i];
      if (!image.pose) {
        ++d.frames_skipped;
        continue;
      }
      const std::string where =
          p.string() + ": " + bag.depth_topic + " image " + std::to_string(i + 1) + "'s pose in WAIST";
      DepthFrame f{p, image.stamp, poseFromQuaternion(image.pose->data(), image.pose->data() + 3, where)};
      f.topic = bag.depth_topic;
      f.recorded_ns = image.recorded_ns;
      d.frames.push_back(std::move(f));
    }
    if (d.frames.empty()) {
      std::ostringstream s;
      s << p.string() << ": none of the " << bag.images.size() << " images on " << bag.depth_topic
        << " has a camera pose in WAIST (tf in /tf and /tf_static does not cover their stamps)";
      throw InputError(s.str());
    }
    if (d.frames_skipped)
      d.notes.push_back(std::to_string(d.frames_skipped) + " of " + std::to_string(bag.images.size()) + " images on " +
                        bag.depth_topic + " skipped: tf gives no camera pose in WAIST at their stamps");
    if (!bag.joint_topic.empty()) attachJointStates(d, jointStatesOf(p, bag));
    return d;
  }

  PointCloud readFrame(const Dataset& d, std::size_t index) const override {
    const DepthFrame& frame = d.frames.at(index);
    const bag::DepthImage image = bagModule().readDepth(frame.file.string(), frame.topic, frame.recorded_ns);
    const std::string what =
        frame.file.string() + ": " + frame.topic + " image at " + std::to_string(frame.timestamp) + " s";
    const CameraIntrinsics& k = d.camera->intrinsics;
    if (image.width != k.width || image.height != k.height)
      throw InputError(what + ": the image is " + sizeText(image.width, image.height) + " but the camera is " +
                       sizeText(k.width, k.height));
    return requireDepth(depthToCloud(image.pixels, k), what);
  }
};

}  // namespace

const DatasetReader& bagReader() {
  static const BagReader reader;
  return reader;
}

}  // namespace cellplan::perception
