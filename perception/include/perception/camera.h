#pragma once
// The depth camera: pinhole intrinsics with the depth image's units, and where it stands in the
// robot's WAIST frame (its calibration). Read from a dataset's camera.yaml.
#include <Eigen/Core>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "geometry/pose.h"

namespace cellplan::perception {

// Depth images and calibrations with a side longer than this are refused: Kinect-class sensors
// have 640 or 1920 pixels; a header claiming 1e6 x 1e6 would ask for terabytes.
constexpr int kMaxImageSide = 8192;

struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  double depth_scale = 5000.0;  // depth image units per metre (TUM: 5000)
  double depth_min = 0.0;       // readings outside [min, max] are dropped
  double depth_max = std::numeric_limits<double>::infinity();

  // Pixel (u, v)'s centre is at image coordinates (u, v): a 640-pixel-wide image has its middle
  // at cx = 319.5. Camera axes: x right, y down, z forward.
  // The ray through pixel (u, v) in the camera frame, scaled to z = 1 (a hit at t is at depth t).
  Eigen::Vector3d rayThrough(double u, double v) const { return {(u - cx) / fx, (v - cy) / fy, 1.0}; }
  // Where a point in the camera frame (z > 0) lands on the image.
  Eigen::Vector2d project(const Eigen::Vector3d& p_camera) const {
    return {cx + fx * p_camera.x() / p_camera.z(), cy + fy * p_camera.y() / p_camera.z()};
  }
};

struct CameraCalibration {
  CameraIntrinsics intrinsics;
  // T_waist_camera (camera axes x right, y down, z forward) for a fixed camera; used for every
  // frame that has no pose of its own.
  std::optional<geometry::Pose> camera_pose;
  // T_waist_world: the frame a dataset's per-frame poses (TUM groundtruth.txt) are given in.
  geometry::Pose world_pose = geometry::Pose::Identity();
};

// camera.yaml ("format: cellplan.camera"). Throws InputError naming the file and the field.
CameraCalibration readCameraCalibration(const std::filesystem::path& file);

// "fx,fy,cx,cy" or "fx,fy,cx,cy,depth_scale" (the command line's way of giving a lone depth PNG its
// camera). The size is left 0: the image gives it, and must have the principal point near its
// centre. Throws InputError naming the flag.
CameraIntrinsics parseIntrinsics(const std::string& text, const std::string& flag);

// Comma-separated numbers, exactly `count` of them (0: any number); throws InputError naming
// `flag` and the item that is not a number.
std::vector<double> parseNumbers(const std::string& text, const std::string& flag, std::size_t count = 0);

// A pose from a translation and a quaternion (x, y, z, w); throws InputError (naming `what`) on
// NaN, a position more than 100 m away, or a quaternion whose norm is not 1 within 1e-3 (a sign of a corrupt or
// mis-ordered file).
geometry::Pose poseFromQuaternion(const double xyz[3], const double xyzw[4], const std::string& what);

}  // namespace cellplan::perception
