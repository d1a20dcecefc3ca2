#include "perception/camera.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"

namespace cellplan::perception {
namespace {

using geometry::InputError;

constexpr std::uintmax_t kMaxCameraFileBytes = 1u << 20;  // a calibration is a few hundred bytes

double number(const YAML::Node& node, const std::string& key, const std::string& where, geometry::NumberRange range) {
  const YAML::Node value = node[key];
  if (!value) throw InputError(where + ": missing '" + key + "'");
  try {
    return geometry::finiteIn(value.as<double>(), range, where + ": '" + key + "'");
  } catch (const YAML::Exception&) {
    throw InputError(where + ": '" + key + "' is not a number");
  }
}

geometry::Pose pose(const YAML::Node& node, const std::string& where) {
  const YAML::Node xyz = node["xyz"], q = node["quaternion"];
  if (!xyz || !xyz.IsSequence() || xyz.size() != 3) throw InputError(where + ": 'xyz' must be [x, y, z]");
  if (!q || !q.IsSequence() || q.size() != 4) throw InputError(where + ": 'quaternion' must be [qx, qy, qz, qw]");
  double t[3], r[4];
  try {
    for (int i = 0; i < 3; ++i) t[i] = xyz[i].as<double>();
    for (int i = 0; i < 4; ++i) r[i] = q[i].as<double>();
  } catch (const YAML::Exception&) {
    throw InputError(where + ": pose values must be numbers");
  }
  return poseFromQuaternion(t, r, where);
}

// The calibration's fields from camera.yaml's root; throws InputError, or a YAML::Exception for a
// field of the wrong kind.
CameraCalibration calibrationOf(const YAML::Node& root, const std::string& where);

}  // namespace

geometry::Pose poseFromQuaternion(const double xyz[3], const double xyzw[4], const std::string& what) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(xyz[i])) throw InputError(what + ": the position is not finite");
    if (std::abs(xyz[i]) > geometry::kCellScale) throw InputError(what + ": the position is more than 100 m away");
  }
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(xyzw[i])) throw InputError(what + ": the quaternion is not finite");
  Eigen::Quaterniond q(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
  // Recorders write unit quaternions to 6+ digits; anything further off is a corrupt or
  // mis-ordered line, not rounding, so it is refused rather than silently normalised.
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    std::ostringstream s;
    s << what << ": the quaternion's norm is " << q.norm() << ", not 1";
    throw InputError(s.str());
  }
  geometry::Pose T = geometry::Pose::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  return T;
}

CameraCalibration readCameraCalibration(const std::filesystem::path& file) {
  const std::string where = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(where + ": no such camera file");
  geometry::checkInputFile(file, kMaxCameraFileBytes);
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw InputError(where + ": not valid YAML (" + geometry::printable(e.what()) + ")");
  }
  try {
    return calibrationOf(root, where);
  } catch (const YAML::Exception& e) {
    // A field of the wrong kind (a pose given as a scalar, a list where a map belongs).
    throw InputError(where + ": " + geometry::printable(e.what()));
  }
}

namespace {

CameraCalibration calibrationOf(const YAML::Node& root, const std::string& where) {
  if (!root.IsMap() || !root["format"] || root["format"].as<std::string>("") != "cellplan.camera")
    throw InputError(where + ": not a camera file (expected 'format: cellplan.camera')");
  CameraCalibration c;
  CameraIntrinsics& k = c.intrinsics;
  k.width = static_cast<int>(number(root, "width", where, {1, kMaxImageSide}));
  k.height = static_cast<int>(number(root, "height", where, {1, kMaxImageSide}));
  // A focal length is positive and, in pixels, within a few image widths of any real lens.
  k.fx = number(root, "fx", where, {1e-3, 1e5});
  k.fy = number(root, "fy", where, {1e-3, 1e5});
  k.cx = number(root, "cx", where, {-kMaxImageSide, 2.0 * kMaxImageSide});
  k.cy = number(root, "cy", where, {-kMaxImageSide, 2.0 * kMaxImageSide});
  k.depth_scale = number(root, "depth_scale", where, {1e-6, 1e9});
  if (root["depth_min"]) k.depth_min = number(root, "depth_min", where, {0, geometry::kCellScale});
  if (root["depth_max"]) k.depth_max = number(root, "depth_max", where, {0, geometry::kCellScale});
  if (k.depth_min >= k.depth_max) throw InputError(where + ": depth_min must be below depth_max");
  if (root["camera_pose"]) c.camera_pose = pose(root["camera_pose"], where + ": camera_pose");
  if (root["world_pose"]) c.world_pose = pose(root["world_pose"], where + ": world_pose");
  return c;
}

}  // namespace

std::vector<double> parseNumbers(const std::string& text, const std::string& flag, std::size_t count) {
  std::vector<double> v;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size() || !std::isfinite(v.back())) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError(flag + " '" + text + "': '" + item + "' is not a finite number");
    }
  }
  if (count && v.size() != count)
    throw InputError(flag + " '" + text + "': expected " + std::to_string(count) + " numbers");
  return v;
}

CameraIntrinsics parseIntrinsics(const std::string& text, const std::string& flag) {
  const std::vector<double> v = parseNumbers(text, flag);
  if (v.size() != 4 && v.size() != 5)
    throw InputError(flag + " '" + text + "': expected fx,fy,cx,cy or fx,fy,cx,cy,depth_scale");
  CameraIntrinsics k;
  k.fx = v[0];
  k.fy = v[1];
  k.cx = v[2];
  k.cy = v[3];
  if (v.size() == 5) k.depth_scale = v[4];
  if (k.fx <= 0 || k.fy <= 0 || k.depth_scale <= 0)
    throw InputError(flag + ": focal lengths and scale must be positive");
  if (std::abs(k.cx) > 2.0 * kMaxImageSide || std::abs(k.cy) > 2.0 * kMaxImageSide)
    throw InputError(flag + ": the principal point is far outside any image");
  k.width = 0;  // unknown until the image is read: checked against the principal point then
  k.height = 0;
  return k;
}

}  // namespace cellplan::perception
