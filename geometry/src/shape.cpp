#include "geometry/shape.h"

#include <sstream>

namespace cellplan::geometry {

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
