#include "geometry/mesh_properties.h"

#include <cmath>
#include <map>

namespace cellplan::geometry {

MeshCheck checkMesh(const TriangleMesh& mesh) {
  // Each undirected edge: how often it is traversed a -> b (a < b) and b -> a.
  std::map<std::pair<int, int>, std::pair<int, int>> edges;
  MeshCheck check;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (triangleArea(mesh, static_cast<int>(t)) < 1e-14) ++check.degenerate_triangles;
    const Eigen::Vector3i& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int a = tri[k], b = tri[(k + 1) % 3];
      auto& count = edges[{std::min(a, b), std::max(a, b)}];
      (a < b ? count.first : count.second) += 1;
    }
  }
  for (const auto& [edge, count] : edges) {
    const int uses = count.first + count.second;
    if (uses == 1) ++check.boundary_edges;
    if (uses > 2) ++check.non_manifold_edges;
    if (uses == 2 && count.first != 1) ++check.misoriented_edges;
  }
  return check;
}

MassProperties massProperties(const TriangleMesh& mesh, double density) {
  // Sum over the tetrahedra (origin, a, b, c): signed volumes, first and second moments.
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // integral of p p^T over the solid
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    const double v = a.dot(b.cross(c)) / 6.0;
    volume += v;
    first += v * (a + b + c) / 4.0;
    // For a tetrahedron with a vertex at the origin: integral p p^T = v/20 (sum x x^T + (sum x)(sum x)^T).
    const Eigen::Vector3d s = a + b + c;
    second += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  MassProperties m;
  m.volume = volume;
  m.mass = density * volume;
  if (std::abs(volume) < 1e-18) return m;
  m.center_of_mass = first / volume;
  const Eigen::Matrix3d about_com = second - volume * m.center_of_mass * m.center_of_mass.transpose();
  m.inertia = density * (about_com.trace() * Eigen::Matrix3d::Identity() - about_com);
  return m;
}

Eigen::Vector3d triangleNormal(const TriangleMesh& mesh, int triangle) {
  const Eigen::Vector3i& t = mesh.triangles[static_cast<std::size_t>(triangle)];
  const Eigen::Vector3d n =
      (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
  const double norm = n.norm();
  return norm > 0.0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::Zero();
}

double triangleArea(const TriangleMesh& mesh, int triangle) {
  const Eigen::Vector3i& t = mesh.triangles[static_cast<std::size_t>(triangle)];
  return 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).norm();
}

std::vector<Facet> planarFacets(const TriangleMesh& mesh, double angle_tolerance, double distance_tolerance) {
  std::vector<Facet> facets;
  const double cos_tolerance = std::cos(angle_tolerance);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const int tri = static_cast<int>(t);
    const Eigen::Vector3d n = triangleNormal(mesh, tri);
    if (n.isZero()) continue;
    const double offset = n.dot(mesh.vertices[mesh.triangles[t][0]]);
    const double area = triangleArea(mesh, tri);
    auto same = std::find_if(facets.begin(), facets.end(), [&](const Facet& f) {
      return f.normal.dot(n) > cos_tolerance && std::abs(f.offset - offset) < distance_tolerance;
    });
    if (same == facets.end()) {
      facets.push_back({n, offset, area, {tri}});
    } else {
      // Area-weighted normal, so a facet of many triangles is not biased by the first one.
      same->normal = (same->normal * same->area + n * area).normalized();
      same->area += area;
      same->triangles.push_back(tri);
    }
  }
  return facets;
}

}  // namespace cellplan::geometry
