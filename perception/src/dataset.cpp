// Dataset listings: which frames there are, their timestamps and camera poses; the readers of the
// layouts of a file per frame, and the list of readers.
#include "perception/dataset.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "dataset_readers.h"
#include "frame_reader.h"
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
    if (!fs::is_regular_file(f.file))
      throw InputError(at(listing, l.line) + ": " + f.file.string() + " does not exist");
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
  if (fs::exists(joints)) attachJointStates(d, readJointStates(joints));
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

// The readers of the layouts whose frames are a file each.

bool isDirectory(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool isFileWithExtension(const fs::path& p, const std::string& extension) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return false;
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == extension;
}

bool hasFile(const fs::path& dir, const char* name) {
  std::error_code ec;
  return fs::exists(dir / name, ec);
}

class TumReader final : public DatasetReader {
 public:
  std::string kind() const override { return "tum"; }
  bool recognises(const fs::path& p) const override { return isDirectory(p) && hasFile(p, "depth.txt"); }
  Dataset open(const fs::path& p, const DatasetOptions& options) const override { return openTum(p, options); }
  PointCloud readFrame(const Dataset& d, std::size_t index) const override {
    return readDepthPngFrame(d.frames.at(index).file, d.camera->intrinsics, true);
  }
};

class PcdFolderReader final : public DatasetReader {
 public:
  std::string kind() const override { return "pcd-folder"; }
  // Any other folder: opening one without .pcd files says that it is neither.
  bool recognises(const fs::path& p) const override { return isDirectory(p) && !hasFile(p, "depth.txt"); }
  // PCD files without poses are separate recordings (each offered by itself), not one.
  bool offered(const fs::path& p) const override { return recognises(p) && hasFile(p, "poses.txt"); }
  Dataset open(const fs::path& p, const DatasetOptions& options) const override { return openPcdFolder(p, options); }
  PointCloud readFrame(const Dataset& d, std::size_t index) const override {
    return readPcdFrame(d.frames.at(index).file);
  }
};

class PcdFileReader final : public DatasetReader {
 public:
  std::string kind() const override { return "pcd"; }
  bool recognises(const fs::path& p) const override { return isFileWithExtension(p, ".pcd"); }
  Dataset open(const fs::path& p, const DatasetOptions& options) const override {
    Dataset d{p, DatasetLayout::PcdFile, std::nullopt, {{p, 0.0, std::nullopt}}};
    if (options.camera_file) {
      d.camera = readCameraCalibration(*options.camera_file);
      d.frames[0].camera_pose = d.camera->camera_pose;
    }
    return d;
  }
  PointCloud readFrame(const Dataset& d, std::size_t index) const override {
    return readPcdFrame(d.frames.at(index).file);
  }
};

class DepthPngReader final : public DatasetReader {
 public:
  std::string kind() const override { return "png"; }
  bool recognises(const fs::path& p) const override { return isFileWithExtension(p, ".png"); }
  Dataset open(const fs::path& p, const DatasetOptions& options) const override {
    Dataset d{p, DatasetLayout::DepthPng, std::nullopt, {{p, 0.0, std::nullopt}}};
    if (options.camera_file) {
      d.camera = readCameraCalibration(*options.camera_file);
    } else if (options.intrinsics) {
      d.camera = CameraCalibration{*options.intrinsics, std::nullopt, geometry::Pose::Identity()};
    } else {
      throw InputError(p.string() +
                       ": a depth PNG needs its camera: give --intrinsics fx,fy,cx,cy[,scale] or --camera");
    }
    d.frames[0].camera_pose = d.camera->camera_pose;
    return d;
  }
  PointCloud readFrame(const Dataset& d, std::size_t index) const override {
    // A calibration file gives the size; --intrinsics leave it to the image.
    return readDepthPngFrame(d.frames.at(index).file, d.camera->intrinsics, d.camera->intrinsics.width > 0);
  }
};

}  // namespace

void attachJointStates(Dataset& d, JointStates states) {
  for (DepthFrame& f : d.frames) {
    const JointStateSample* s = nearestJointState(states, f.timestamp);
    if (!s) {
      std::ostringstream msg;
      msg.precision(17);
      msg << states.file.string() << ": no joint state within " << kMaxJointStateOffset << " s of depth frame "
          << f.timestamp;
      throw InputError(msg.str());
    }
    f.joint_state = static_cast<std::size_t>(s - states.samples.data());
  }
  d.joint_states = std::move(states);
}

std::string toString(DatasetLayout layout) {
  switch (layout) {
    case DatasetLayout::Tum:
      return "TUM RGB-D folder";
    case DatasetLayout::PcdFile:
      return "PCD file";
    case DatasetLayout::PcdFolder:
      return "folder of PCD files";
    case DatasetLayout::DepthPng:
      return "depth PNG";
    case DatasetLayout::Bag:
      return "ROS bag";
  }
  return "?";
}

bool Dataset::posed() const {
  return !frames.empty() &&
         std::all_of(frames.begin(), frames.end(), [](const DepthFrame& f) { return f.camera_pose.has_value(); });
}

const std::vector<const DatasetReader*>& datasetReaders() {
  static const TumReader tum;
  static const PcdFolderReader pcd_folder;
  static const PcdFileReader pcd_file;
  static const DepthPngReader png;
  static const std::vector<const DatasetReader*> readers{&tum, &pcd_folder, &pcd_file, &png, &bagReader()};
  return readers;
}

const DatasetReader* datasetReaderFor(const fs::path& path) {
  for (const DatasetReader* reader : datasetReaders())
    if (reader->recognises(path)) return reader;
  return nullptr;
}

Dataset openDataset(const fs::path& input, const DatasetOptions& options) {
  std::error_code ec;
  if (!fs::exists(input, ec)) throw InputError(input.string() + ": no such file or folder");
  const DatasetReader* reader = datasetReaderFor(input);
  if (!reader)
    throw InputError(
        input.string() +
        ": not a dataset (expected a TUM folder, a folder of PCD files, a .pcd, a depth .png or a ROS .bag)");
  Dataset d = reader->open(input, options);
  d.reader = reader;
  return d;
}

PointCloud readFrame(const Dataset& dataset, std::size_t index) {
  if (!dataset.reader)
    throw std::logic_error(dataset.source.string() + ": a dataset not opened by openDataset has no reader");
  return dataset.reader->readFrame(dataset, index);
}

}  // namespace cellplan::perception
