// Dataset listings: which frames there are, their timestamps and camera poses.
#include "perception/dataset.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "text_listing.h"

namespace cellplan::perception {
namespace {

namespace fs = std::filesystem;
using geometry::InputError;

// Association window between a depth frame and its pose line, as TUM's associate.py uses.
constexpr double kMaxPoseOffset = 0.02;

struct StampedPose {
  double timestamp;
  geometry::Pose pose;
};

std::vector<StampedPose> readPoses(const fs::path& file) {
  std::vector<StampedPose> poses;
  for (const ListLine& l : readListing(file)) {
    if (l.fields.size() != 8) throw InputError(at(file, l.line) + ": expected 'timestamp tx ty tz qx qy qz qw'");
    double v[8];
    for (int i = 0; i < 8; ++i) v[i] = toNumber(l.fields[i], file, l.line);
    if (!poses.empty() && v[0] <= poses.back().timestamp)
      throw InputError(at(file, l.line) + ": timestamps out of order");
    poses.push_back({v[0], poseFromQuaternion(v + 1, v + 4, at(file, l.line))});
  }
  if (poses.empty()) throw InputError(file.string() + ": no poses");
  return poses;
}

CameraCalibration cameraOf(const fs::path& dir, const DatasetOptions& options) {
  if (options.camera_file) return readCameraCalibration(*options.camera_file);
  const fs::path file = dir / "camera.yaml";
  if (!fs::exists(file)) throw InputError(dir.string() + ": no camera.yaml (give the calibration with --camera)");
  return readCameraCalibration(file);
}

Dataset openTum(const fs::path& dir, const DatasetOptions& options) {
  Dataset d{dir, DatasetLayout::Tum, cameraOf(dir, options), {}};
  const fs::path listing = dir / "depth.txt";
  for (const ListLine& l : readListing(listing)) {
    if (l.fields.size() < 2) throw InputError(at(listing, l.line) + ": expected 'timestamp file'");
    DepthFrame f{dir / l.fields[1], toNumber(l.fields[0], listing, l.line), std::nullopt};
    if (!d.frames.empty() && f.timestamp <= d.frames.back().timestamp)
      throw InputError(at(listing, l.line) + ": timestamps out of order");
    if (!fs::is_regular_file(f.file)) throw InputError(at(listing, l.line) + ": " + f.file.string() + " does not exist");
    d.frames.push_back(std::move(f));
  }
  if (d.frames.empty()) throw InputError(listing.string() + ": lists no frames");

  const fs::path truth = dir / "groundtruth.txt";
  if (fs::exists(truth)) {
    const std::vector<StampedPose> poses = readPoses(truth);
    for (DepthFrame& f : d.frames) {
      const StampedPose* p = nearestInTime(poses, f.timestamp, kMaxPoseOffset);
      if (!p) {
        std::ostringstream s;
        s.precision(17);
        s << truth.string() << ": no pose within " << kMaxPoseOffset << " s of depth frame " << f.timestamp;
        throw InputError(s.str());
      }
      f.camera_pose = d.camera->world_pose * p->pose;
    }
  } else {
    for (DepthFrame& f : d.frames) f.camera_pose = d.camera->camera_pose;
  }

  const fs::path joints = dir / "joint_states.txt";
  if (fs::exists(joints)) {
    d.joint_states = readJointStates(joints);
    for (DepthFrame& f : d.frames) {
      const JointStateSample* s = nearestJointState(*d.joint_states, f.timestamp);
      if (!s) {
        std::ostringstream msg;
        msg.precision(17);
        msg << joints.string() << ": no joint state within " << kMaxJointStateOffset << " s of depth frame " << f.timestamp;
        throw InputError(msg.str());
      }
      f.joint_state = static_cast<std::size_t>(s - d.joint_states->samples.data());
    }
  }
  return d;
}

// A folder of PCD files, in name order; poses.txt ("file tx ty tz qx qy qz qw") when they have them.
Dataset openPcdFolder(const fs::path& dir, const DatasetOptions& options) {
  Dataset d{dir, DatasetLayout::PcdFolder, std::nullopt, {}};
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".pcd") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(dir.string() + ": neither a TUM dataset (depth.txt) nor any .pcd files");
  if (options.camera_file || fs::exists(dir / "camera.yaml")) d.camera = cameraOf(dir, options);
  std::map<std::string, geometry::Pose> poses;
  const fs::path listing = dir / "poses.txt";
  if (fs::exists(listing)) {
    for (const ListLine& l : readListing(listing)) {
      if (l.fields.size() != 8) throw InputError(at(listing, l.line) + ": expected 'file tx ty tz qx qy qz qw'");
      double v[7];
      for (int i = 0; i < 7; ++i) v[i] = toNumber(l.fields[i + 1], listing, l.line);
      poses[l.fields[0]] = poseFromQuaternion(v, v + 3, at(listing, l.line));
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    DepthFrame f{files[i], static_cast<double>(i), std::nullopt};
    if (auto it = poses.find(files[i].filename().string()); it != poses.end()) {
      f.camera_pose = (d.camera ? d.camera->world_pose : geometry::Pose::Identity()) * it->second;
    } else if (!poses.empty()) {
      throw InputError(listing.string() + ": no pose for " + files[i].filename().string());
    } else if (d.camera) {
      f.camera_pose = d.camera->camera_pose;
    }
    d.frames.push_back(std::move(f));
  }
  return d;
}

}  // namespace

std::string toString(DatasetLayout layout) {
  switch (layout) {
    case DatasetLayout::Tum: return "TUM RGB-D folder";
    case DatasetLayout::PcdFile: return "PCD file";
    case DatasetLayout::PcdFolder: return "folder of PCD files";
    case DatasetLayout::DepthPng: return "depth PNG";
  }
  return "?";
}

bool Dataset::posed() const {
  return !frames.empty() && std::all_of(frames.begin(), frames.end(), [](const DepthFrame& f) { return f.camera_pose.has_value(); });
}

Dataset openDataset(const fs::path& input, const DatasetOptions& options) {
  if (!fs::exists(input)) throw InputError(input.string() + ": no such file or folder");
  if (fs::is_directory(input)) {
    if (fs::exists(input / "depth.txt")) return openTum(input, options);
    return openPcdFolder(input, options);
  }
  std::string ext = input.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".pcd") {
    Dataset d{input, DatasetLayout::PcdFile, std::nullopt, {{input, 0.0, std::nullopt}}};
    if (options.camera_file) {
      d.camera = readCameraCalibration(*options.camera_file);
      d.frames[0].camera_pose = d.camera->camera_pose;
    }
    return d;
  }
  if (ext == ".png") {
    Dataset d{input, DatasetLayout::DepthPng, std::nullopt, {{input, 0.0, std::nullopt}}};
    if (options.camera_file) {
      d.camera = readCameraCalibration(*options.camera_file);
    } else if (options.intrinsics) {
      d.camera = CameraCalibration{*options.intrinsics, std::nullopt, geometry::Pose::Identity()};
    } else {
      throw InputError(input.string() + ": a depth PNG needs its camera: give --intrinsics fx,fy,cx,cy[,scale] or --camera");
    }
    d.frames[0].camera_pose = d.camera->camera_pose;
    return d;
  }
  throw InputError(input.string() + ": not a dataset (expected a TUM folder, a folder of PCD files, a .pcd or a depth .png)");
}

}  // namespace cellplan::perception
