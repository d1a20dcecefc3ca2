#pragma once
// Geometric primitives and triangle meshes: the project's own shape types. FCL's types stay in src/.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "geometry/pose.h"

namespace cellplan::geometry {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  // indices into vertices, counter-clockwise seen from outside

  bool empty() const { return triangles.empty(); }
};

// Adds `part`'s vertices and triangles to `mesh`.
void appendMesh(TriangleMesh& mesh, const TriangleMesh& part);

// Adds an axis-aligned box as 8 corners of its own and 12 outward-wound triangles.
void appendBox(TriangleMesh& mesh, const Eigen::AlignedBox3d& box);

struct Box {
  Eigen::Vector3d size;  // full edge lengths, centred on the shape frame
};
struct Sphere {
  double radius;
};
struct Cylinder {  // axis along the shape frame's z, centred
  double radius;
  double length;
};
struct Capsule {  // cylinder of `length` along z, closed by hemispheres
  double radius;
  double length;
};
struct Mesh {
  std::shared_ptr<const TriangleMesh> mesh;
  bool convex = false;  // true: treated as a convex polyhedron (the mesh is its own hull)
};

using ShapeGeometry = std::variant<Box, Sphere, Cylinder, Capsule, Mesh>;

// A shape placed in the frame of whatever owns it (a link, an object, the world).
struct PlacedShape {
  ShapeGeometry geometry;
  Pose pose = Pose::Identity();
};

std::string describe(const ShapeGeometry& shape);

// A sphere around the shape: its centre in the shape's frame and its radius.
std::pair<Eigen::Vector3d, double> boundingSphere(const ShapeGeometry& shape);

// The shape's surface as triangles in its own frame, wound outward: a box exactly, spheres,
// cylinders and capsules with `segments` vertices around (their vertices on the true surface: 32
// keep the facets within 0.5 % of the radius of it, 0.2 mm on a 4 cm link), a mesh as it is.
TriangleMesh triangulated(const ShapeGeometry& shape, int segments = 32);

}  // namespace cellplan::geometry
