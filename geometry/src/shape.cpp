#include "geometry/shape.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace cellplan::geometry {

void appendMesh(TriangleMesh& mesh, const TriangleMesh& part) {
  const int base = static_cast<int>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), part.vertices.begin(), part.vertices.end());
  for (const Eigen::Vector3i& t : part.triangles) mesh.triangles.push_back(t + Eigen::Vector3i::Constant(base));
}

void appendBox(TriangleMesh& mesh, const Eigen::AlignedBox3d& box) {
  const int base = static_cast<int>(mesh.vertices.size());
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back(i & 1 ? box.max().x() : box.min().x(), i & 2 ? box.max().y() : box.min().y(),
                               i & 4 ? box.max().z() : box.min().z());
  }
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) mesh.triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
}

namespace {

// A solid of revolution about z from its profile, bottom to top: (radius, z) points, a radius of
// 0 being a pole on the axis. Consecutive rings are joined by quads, a pole to its ring by a fan.
TriangleMesh revolved(const std::vector<Eigen::Vector2d>& profile, int segments) {
  TriangleMesh mesh;
  std::vector<std::vector<int>> rings;  // vertex indices; one for a pole
  for (const Eigen::Vector2d& p : profile) {
    std::vector<int> ring;
    const int count = p.x() > 0 ? segments : 1;
    for (int j = 0; j < count; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / segments;
      ring.push_back(static_cast<int>(mesh.vertices.size()));
      mesh.vertices.emplace_back(p.x() * std::cos(phi), p.x() * std::sin(phi), p.y());
    }
    rings.push_back(std::move(ring));
  }
  for (std::size_t k = 0; k + 1 < rings.size(); ++k) {
    const std::vector<int>& a = rings[k];
    const std::vector<int>& b = rings[k + 1];
    for (int j = 0; j < segments; ++j) {
      const int n = (j + 1) % segments;
      if (a.size() == 1) {
        mesh.triangles.emplace_back(a[0], b[n], b[j]);
      } else if (b.size() == 1) {
        mesh.triangles.emplace_back(a[j], a[n], b[0]);
      } else {
        mesh.triangles.emplace_back(a[j], a[n], b[n]);
        mesh.triangles.emplace_back(a[j], b[n], b[j]);
      }
    }
  }
  return mesh;
}

// A capsule's profile (a sphere's with no length): the lower hemisphere from its pole to the
// equator at -half, the upper from +half to its pole.
std::vector<Eigen::Vector2d> capsuleProfile(double radius, double half, int segments) {
  const int quarter = std::max(2, segments / 4);
  std::vector<Eigen::Vector2d> profile;
  for (int i = 0; i <= quarter; ++i) {
    const double a = 0.5 * std::numbers::pi * i / quarter;  // from the pole
    profile.emplace_back(radius * std::sin(a), -half - radius * std::cos(a));
  }
  for (int i = half > 0 ? quarter : quarter - 1; i >= 0; --i) {
    const double a = 0.5 * std::numbers::pi * i / quarter;
    profile.emplace_back(radius * std::sin(a), half + radius * std::cos(a));
  }
  return profile;
}

TriangleMesh boxMesh(const Eigen::Vector3d& size) {
  TriangleMesh mesh;
  appendBox(mesh, Eigen::AlignedBox3d(-size / 2, size / 2));
  return mesh;
}

}  // namespace

TriangleMesh triangulated(const ShapeGeometry& shape, int segments) {
  segments = std::max(segments, 8);
  return std::visit(
      [segments](const auto& s) -> TriangleMesh {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Box>) {
          return boxMesh(s.size);
        } else if constexpr (std::is_same_v<T, Sphere>) {
          return revolved(capsuleProfile(s.radius, 0.0, segments), segments);
        } else if constexpr (std::is_same_v<T, Cylinder>) {
          const double h = s.length / 2;
          return revolved({{0, -h}, {s.radius, -h}, {s.radius, h}, {0, h}}, segments);
        } else if constexpr (std::is_same_v<T, Capsule>) {
          return revolved(capsuleProfile(s.radius, s.length / 2, segments), segments);
        } else {
          return *s.mesh;
        }
      },
      shape);
}

std::string describe(const ShapeGeometry& shape) {
  std::ostringstream out;
  std::visit(
      [&out](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Box>) {
          out << "box " << s.size.x() << " x " << s.size.y() << " x " << s.size.z();
        } else if constexpr (std::is_same_v<T, Sphere>) {
          out << "sphere r " << s.radius;
        } else if constexpr (std::is_same_v<T, Cylinder>) {
          out << "cylinder r " << s.radius << " l " << s.length;
        } else if constexpr (std::is_same_v<T, Capsule>) {
          out << "capsule r " << s.radius << " l " << s.length;
        } else {
          out << (s.convex ? "convex mesh " : "mesh ") << s.mesh->triangles.size() << " triangles";
        }
      },
      shape);
  return out.str();
}

std::pair<Eigen::Vector3d, double> boundingSphere(const ShapeGeometry& geometry) {
  return std::visit(
      [](const auto& s) -> std::pair<Eigen::Vector3d, double> {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Box>) {
          return {Eigen::Vector3d::Zero(), 0.5 * s.size.norm()};
        } else if constexpr (std::is_same_v<T, Sphere>) {
          return {Eigen::Vector3d::Zero(), s.radius};
        } else if constexpr (std::is_same_v<T, Cylinder>) {
          return {Eigen::Vector3d::Zero(), std::hypot(s.radius, 0.5 * s.length)};
        } else if constexpr (std::is_same_v<T, Capsule>) {
          return {Eigen::Vector3d::Zero(), 0.5 * s.length + s.radius};
        } else {
          if (!s.mesh || s.mesh->vertices.empty()) return {Eigen::Vector3d::Zero(), 0.0};
          Eigen::AlignedBox3d box;
          for (const auto& v : s.mesh->vertices) box.extend(v);
          const Eigen::Vector3d centre = box.center();
          double r = 0.0;
          for (const auto& v : s.mesh->vertices) r = std::max(r, (v - centre).norm());
          return {centre, r};
        }
      },
      geometry);
}

}  // namespace cellplan::geometry
