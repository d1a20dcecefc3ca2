#pragma once
// Support surfaces: the horizontal planes things can be put on (table, tray floor, box floor,
// box tops), each as a polygon that follows the data (concave where the data is).
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "geometry/scene.h"
#include "perception/point_cloud.h"

namespace cellplan::perception {

struct SupportSurfaceOptions {
  double max_tilt_deg = 10.0;      // a surface's normal within this of "up"
  double plane_tolerance = 0.006;  // points within this of a plane belong to it (about 3 sigma at 1.5 m)
  double min_area = 0.0025;        // 5 x 5 cm: the smallest footprint worth a placement
  double cell = 0.01;              // the occupancy grid the polygon is traced on
  int close_cells = 2;             // gaps up to this many cells (missing readings) are bridged
  double simplify = 0.01;          // Douglas-Peucker tolerance of the traced outline: a cell, so one-cell stairs go
  // Fused points are voxel centroids, which sit half a voxel inside the edge they sample: the
  // outline is pushed out by this much (perceive sets it to half its voxel).
  double edge_allowance = 0.0025;
  // With views, a strip of a plane hidden beyond what was seen of it is followed this far: the
  // strip a 10 cm wall hides 50 cm off the axis of an overhead camera 1 m up.
  double hidden_reach = 0.05;
};

struct FoundSurface {
  geometry::SupportSurface surface;
  std::vector<std::size_t> inliers;  // indices into the cloud
  double rms = 0.0;                  // of the inliers' distances to the plane
};

// True when a point on a plane was hidden from every view that could have seen it (something
// stood in front of it) and no view saw through it: the surface may go on there.
using HiddenTest = std::function<bool(const Eigen::Vector3d& point)>;

// Horizontal planes of a cloud with normals, largest first, ids "surface_0", "surface_1"...
// Candidates are the points whose normal is within max_tilt of `up`; planes are taken by peaks
// of their height histogram, refitted by least squares, split into connected regions on the
// plane; each region's outer boundary is its polygon. With `hidden`, the cells of a plane that
// lie within the hull of what was seen of it and were hidden (under and behind the things that
// stand on it) count as the plane: a table goes on under a box standing on it. Beyond that hull,
// so do the strips of it that walls hide, where nothing was seen over them and what was seen
// bounds them: a box's floor goes on to its walls.
std::vector<FoundSurface> findSupportSurfaces(const PointCloud& cloud, const Eigen::Vector3d& up,
                                              const SupportSurfaceOptions& options = {},
                                              const HiddenTest& hidden = {});

// The largest plane of the cloud (RANSAC), its normal turned to face `viewpoint`: "up" when the
// dataset has no camera pose and the supporting plane dominates the view. Returns the normal and
// fills `inliers` with the number of points on it.
Eigen::Vector3d dominantPlaneNormal(const PointCloud& cloud, const Eigen::Vector3f& viewpoint,
                                    double distance_threshold, std::size_t* inliers = nullptr);

}  // namespace cellplan::perception
