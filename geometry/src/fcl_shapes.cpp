#include "fcl_shapes.h"

namespace cellplan::geometry {
namespace {

std::shared_ptr<fcl::CollisionGeometryd> meshToFcl(const Mesh& m) {
  const TriangleMesh& mesh = *m.mesh;
  if (m.convex) {
    auto vertices = std::make_shared<std::vector<fcl::Vector3d>>(mesh.vertices.begin(), mesh.vertices.end());
    auto faces = std::make_shared<std::vector<int>>();  // FCL's face list: count, then the indices
    for (const auto& t : mesh.triangles) faces->insert(faces->end(), {3, t[0], t[1], t[2]});
    return std::make_shared<fcl::Convexd>(vertices, static_cast<int>(mesh.triangles.size()), faces);
  }
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    triangles.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                           static_cast<std::size_t>(t[2]));
  }
  bvh->beginModel();
  bvh->addSubModel(mesh.vertices, triangles);
  bvh->endModel();
  return bvh;
}

}  // namespace

std::shared_ptr<fcl::CollisionGeometryd> toFcl(const ShapeGeometry& shape) {
  return std::visit(
      [](const auto& s) -> std::shared_ptr<fcl::CollisionGeometryd> {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Box>) {
          return std::make_shared<fcl::Boxd>(s.size);
        } else if constexpr (std::is_same_v<T, Sphere>) {
          return std::make_shared<fcl::Sphered>(s.radius);
        } else if constexpr (std::is_same_v<T, Cylinder>) {
          return std::make_shared<fcl::Cylinderd>(s.radius, s.length);
        } else if constexpr (std::is_same_v<T, Capsule>) {
          return std::make_shared<fcl::Capsuled>(s.radius, s.length);
        } else {
          return meshToFcl(s);
        }
      },
      shape);
}

FclShape toFclShape(const PlacedShape& shape) {
  const auto [centre, radius] = boundingSphere(shape.geometry);
  return FclShape{toFcl(shape.geometry), shape.pose, shape.pose * centre, radius};
}

CollisionGeometry::CollisionGeometry(const std::vector<PlacedShape>& shapes) {
  auto impl = std::make_shared<Impl>();
  for (const auto& s : shapes) {
    impl->shapes.push_back(toFclShape(s));
    impl->shapes.back().geometry->computeLocalAABB();  // once: collide() reads aabb_local
  }
  impl_ = std::move(impl);
}

}  // namespace cellplan::geometry
