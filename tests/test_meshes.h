#pragma once
// Closed, outward-wound test meshes built in code: boxes, cylinders, prisms of a polygon.

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "geometry/shape.h"

namespace cellplan::test {

// A box centred on the origin: 8 corners, 12 triangles.
inline geometry::TriangleMesh boxMesh(const Eigen::Vector3d& size) {
  geometry::TriangleMesh mesh;
  geometry::appendBox(mesh, Eigen::AlignedBox3d(-size / 2, size / 2));
  return mesh;
}

// The prism of a counter-clockwise polygon in the x-y plane, from z = 0 to z = height. The caps
// are fanned from polygon[0], which must see every other corner (true for convex polygons and
// for an L from its inner corner).
inline geometry::TriangleMesh prismMesh(const std::vector<Eigen::Vector2d>& polygon, double height) {
  geometry::TriangleMesh mesh;
  const int n = static_cast<int>(polygon.size());
  for (const auto& p : polygon) mesh.vertices.emplace_back(p.x(), p.y(), 0.0);
  for (const auto& p : polygon) mesh.vertices.emplace_back(p.x(), p.y(), height);
  for (int i = 1; i + 1 < n; ++i) {
    mesh.triangles.emplace_back(0, i + 1, i);          // bottom, facing -z
    mesh.triangles.emplace_back(n, n + i, n + i + 1);  // top, facing +z
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    mesh.triangles.emplace_back(i, j, n + j);
    mesh.triangles.emplace_back(i, n + j, n + i);
  }
  return mesh;
}

inline geometry::TriangleMesh cylinderMesh(double radius, double height, int segments) {
  std::vector<Eigen::Vector2d> circle;
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * std::numbers::pi * i / segments;
    circle.emplace_back(radius * std::cos(a), radius * std::sin(a));
  }
  return prismMesh(circle, height);
}

}  // namespace cellplan::test
