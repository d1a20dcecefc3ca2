#pragma once
// A known model of a perceived object, fitted to what the camera saw of it: an initial alignment
// from the object's oriented box (each of the model's six faces down, four headings), refined by
// ICP (PCL) from the seen points to the model's surface; the best fit that stands on the object's
// support (its lowest point within 1 cm of the plane) kept. Its quality is
// measured on the seen points (their distances to the model's surface, exactly, triangle by
// triangle), and against what the cameras saw to be empty: a model larger than the object fits its
// seen side as well, but then fills space the views saw through. A poor fit is refused with the
// numbers: a wrong model, or the wrong object.
#include <cstddef>
#include <limits>
#include <string>

#include "geometry/pose.h"
#include "geometry/scene.h"
#include "geometry/shape.h"
#include "perception/occupancy.h"
#include "perception/point_cloud.h"

namespace cellplan::perception {

struct RegistrationOptions {
  // A fit is accepted when the seen points lie this close to the model's surface: an RMS within
  // 6 mm (a Kinect's 3 sigma at 1.2 m, and the fusion voxel's half), and 70 % of them within
  // inlier_distance (the rest: mixed pixels at its edges, the table's points at its foot).
  double max_rms = 0.006;
  double min_inlier_share = 0.7;
  double inlier_distance = 0.01;
  // At most this share of the fitted model's surface, each point tested one voxel inside the model
  // (the voxels the true surface cuts are partly free), may lie in voxels the views saw empty.
  double max_in_free = 0.1;
  double max_standing_gap = 0.01;      // m the fitted model's lowest point may lie off the support's plane
  double object_margin = 0.01;         // the cloud's points within this of the object's mesh are its seen points
  std::size_t surface_samples = 4000;  // points of the model's surface ICP fits to
};

struct ModelFit {
  geometry::Pose T_scene_model = geometry::Pose::Identity();
  double rms = 0.0;           // m, of the seen points' distances to the fitted model's surface
  double inlier_share = 0.0;  // of the seen points within inlier_distance of it
  double in_free = 0.0;       // share of the model's surface in space seen empty (without a map: 0)
  std::size_t points = 0;     // seen points fitted
  double standing = std::numeric_limits<double>::infinity();  // m its lowest point over the support's plane
  bool accepted = false;
  std::string why;  // the fit in words, and when refused, against which limit
};

// Fits `model` (a closed mesh in its own frame, metres) to the points of `cloud` (the perceived
// cell's, in the scene's frame) that lie on `object`; `seen`: the cell's occupancy map, if any. Throws InputError when
// the object has fewer than 20 seen points or the model no area.
ModelFit registerModel(const geometry::TriangleMesh& model, const PointCloud& cloud,
                       const geometry::PerceivedObject& object, const OccupancyMap* seen = nullptr,
                       const RegistrationOptions& options = {});

}  // namespace cellplan::perception
