#pragma once
// What a triangle mesh is: closed or not, its volume, centre of mass and inertia, its planar facets.

#include <Eigen/Core>
#include <vector>

#include "geometry/shape.h"

namespace cellplan::geometry {

struct MeshCheck {
  std::size_t boundary_edges = 0;        // edges used by one triangle: holes
  std::size_t non_manifold_edges = 0;    // edges used by three or more
  std::size_t misoriented_edges = 0;     // edges both neighbours traverse the same way
  std::size_t degenerate_triangles = 0;  // zero area
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0 && misoriented_edges == 0; }
};
MeshCheck checkMesh(const TriangleMesh& mesh);

// Of the solid a closed, outward-wound mesh bounds, with uniform density (kg/m^3).
struct MassProperties {
  double volume = 0.0;  // m^3
  double mass = 0.0;    // kg
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // kg m^2, about the centre of mass, mesh axes
};
MassProperties massProperties(const TriangleMesh& mesh, double density);

// Triangles grouped into planes: same outward normal (within angle_tolerance) and same offset
// (within distance_tolerance). A facet's triangles need not be connected.
struct Facet {
  Eigen::Vector3d normal;  // unit, outward
  double offset;           // normal . p = offset on the plane
  double area;
  std::vector<int> triangles;
};
std::vector<Facet> planarFacets(const TriangleMesh& mesh, double angle_tolerance = 1e-3,
                                double distance_tolerance = 1e-5);

Eigen::Vector3d triangleNormal(const TriangleMesh& mesh, int triangle);  // unit, zero if degenerate
double triangleArea(const TriangleMesh& mesh, int triangle);

}  // namespace cellplan::geometry
