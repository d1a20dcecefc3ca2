#pragma once
// Obstacles: whatever is not a support surface, as convex polyhedra for the collision world.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "geometry/scene.h"
#include "perception/point_cloud.h"
#include "perception/support_surfaces.h"

namespace cellplan::perception {

struct ObstacleOptions {
  double cluster_tolerance = 0.02;   // points closer than this are one object
  int min_cluster_points = 20;       // smaller clusters are noise
  double slab_thickness = 0.01;      // support surfaces become slabs this thick below the plane
  double slab_margin = 0.005;        // ... and this much wider than their outline (half its grid cell)
  double min_wall_thickness = 0.01;  // a wall seen from one side is taken this thick behind it
  double wall_tolerance = 0.006;     // points within this of a wall's plane belong to it
  double min_wall_area = 0.0015;     // smaller vertical patches are not walls
  double swallow_margin = 0.01;      // without views: a hull swallows free space when other points lie this deep inside
  double swallow_share = 0.2;        // with views: ... when this share of its inside was seen to be empty
};

// True when some view saw past the point (it is empty space).
using FreeTest = std::function<bool(const Eigen::Vector3d& point)>;

// The points on no support surface, split where no chain of points nearer than
// cluster_tolerance joins them; clusters of min_cluster_points or more, largest first (cloud
// indices). What the obstacles are made of, and what objects are found in (objects.h).
std::vector<std::vector<std::size_t>> offSurfaceClusters(const PointCloud& cloud,
                                                         const std::vector<FoundSurface>& surfaces,
                                                         const ObstacleOptions& options = {});

// Support surfaces as slabs (one per convex piece of a concave polygon); the other points
// clustered, each cluster's convex hull kept unless it would swallow free space, as the inside
// of a box or cage, in which case the cluster's walls (vertical planes) become slabs and the rest
// hulls of its own. With `seen_free` (the frames' evidence), "swallows" means a share of the
// hull's inside was seen empty, and every polyhedron standing over a support surface is carried
// down to it through the space no view saw into (what hides under a box top is taken as box, as
// a collision model must); without it, points of other things deep inside a hull say so.
// `viewpoint` is where the camera was (the side walls were seen from).
std::vector<geometry::Obstacle> buildObstacles(const PointCloud& cloud, const std::vector<FoundSurface>& surfaces,
                                               const Eigen::Vector3d& up, const Eigen::Vector3d& viewpoint,
                                               const ObstacleOptions& options = {}, const FreeTest& seen_free = {});
// The same from clusters offSurfaceClusters has made (perceive makes them once for obstacles and objects).
std::vector<geometry::Obstacle> buildObstacles(const PointCloud& cloud, const std::vector<FoundSurface>& surfaces,
                                               const std::vector<std::vector<std::size_t>>& clusters,
                                               const Eigen::Vector3d& up, const Eigen::Vector3d& viewpoint,
                                               const ObstacleOptions& options, const FreeTest& seen_free);

}  // namespace cellplan::perception
