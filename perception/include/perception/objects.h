#pragma once
// Objects: what stands on a support surface, each a candidate for the robot to move (scene.json
// `objects`). Perception's clusters of the points off every surface (obstacles.h) are taken one
// by one; a cluster is an object when its lowest seen point is within standing_gap of a support
// surface under it and it is no larger than max_extent. A smaller support surface found over
// that support, whose points lie within the cluster's footprint, is the object's top (a box's
// lid is a surface too) and its points are the object's.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "geometry/scene.h"
#include "perception/point_cloud.h"
#include "perception/support_surfaces.h"

namespace cellplan::perception {

struct ObjectCandidateOptions {
  // The foot of a thing is seen a little up its sides, and a Kinect loses a centimetre or two
  // where a face meets the table (mixed pixels, the outlier filter): 3 cm, not the obstacle
  // stage's 2 cm, so that a real box on a real table stands.
  double standing_gap = 0.03;
  // Larger is the cell's structure (a shelf, a wall, the room), not a part to pick up: the
  // HiroNX hand opens to 10 cm, and a two-hand carry spans under 60 cm.
  double max_extent = 0.6;
  std::size_t min_points = 50;  // fewer is noise or a sliver, not an object to grasp
  double top_margin = 0.02;     // a top's points may lie this far out of the sides' footprint (voxels, noise)
};

// Candidates, largest first, ids "object_0", "object_1", ...; each's mesh in its own frame
// (geometry::PerceivedObject says which). clusters: cloud indices, as offSurfaceClusters gives.
std::vector<geometry::PerceivedObject> findObjects(const PointCloud& cloud, const std::vector<FoundSurface>& surfaces,
                                                   const std::vector<std::vector<std::size_t>>& clusters,
                                                   const Eigen::Vector3d& up,
                                                   const ObjectCandidateOptions& options = {});

}  // namespace cellplan::perception
