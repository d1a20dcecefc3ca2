#include "geometry/shape.h"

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

}  // namespace cellplan::geometry
