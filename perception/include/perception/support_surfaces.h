#pragma once
// Support surfaces: the horizontal planes things can be put on (table, tray floor, box floor,
// box tops), each as a polygon that follows the data (concave where the data is).
#include <Eigen/Core>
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
  // A thing stands on a plane when its lowest seen point is within this of it: the foot of a
  // thing's face is seen a few millimetres up (the plane's points take the first plane_tolerance),
  // a rounded or bevelled foot a centimetre more; an arm or a shelf over the plane is higher.
  double standing_gap = 0.02;
  // A hole inside a surface whose every cell lies within this of the plane seen around it stays
  // in the polygon, as gaps of missing readings are bridged: nothing standing on the plane hides
  // in it unseen (its top would have been seen), and the unknown obstacle covers the space over
  // it. A hole reaching farther is a shadow: the surface is cut open around it.
  double unseen_reach = 0.03;
};

struct FoundSurface {
  geometry::SupportSurface surface;
  std::vector<std::size_t> inliers;  // indices into the cloud
  double rms = 0.0;                  // of the inliers' distances to the plane
};

// Horizontal planes of a cloud with normals, largest first, ids "surface_0", "surface_1"...
// Candidates are the points whose normal is within max_tilt of `up`; planes are taken by peaks
// of their height histogram, refitted by least squares, split into connected regions on the
// plane. A surface claims only observed support: the cells of its region seen as the plane, and,
// within the region's hull, the footprint of what was seen standing on it (a table goes on under
// a box on it). Not the shadows behind what stands on it, nor the strips of a box's floor that
// its walls hid from every view: no one saw them, something may stand there. A region with such
// a hole inside it is cut open from the hole to its edge (a polygon has no holes), which may cut
// it in pieces, each a surface of its own: a table may be several surfaces in one plane.
std::vector<FoundSurface> findSupportSurfaces(const PointCloud& cloud, const Eigen::Vector3d& up,
                                              const SupportSurfaceOptions& options = {});

// The largest plane of the cloud (RANSAC), its normal turned to face `viewpoint`: "up" when the
// dataset has no camera pose and the supporting plane dominates the view. Returns the normal and
// fills `inliers` with the number of points on it.
Eigen::Vector3d dominantPlaneNormal(const PointCloud& cloud, const Eigen::Vector3f& viewpoint,
                                    double distance_threshold, std::size_t* inliers = nullptr);

}  // namespace cellplan::perception
