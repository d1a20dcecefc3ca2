#pragma once
// Convex hulls of point sets (CGAL's quickhull), as triangle meshes with outward winding.

#include <Eigen/Core>
#include <vector>

#include "geometry/shape.h"

namespace cellplan::geometry {

// Throws InputError when the points do not span a volume (fewer than four, or all coplanar).
TriangleMesh convexHull(const std::vector<Eigen::Vector3d>& points);

// 2-D convex hull, counter-clockwise; collinear points dropped.
std::vector<Eigen::Vector2d> convexHull2d(std::vector<Eigen::Vector2d> points);

}  // namespace cellplan::geometry
