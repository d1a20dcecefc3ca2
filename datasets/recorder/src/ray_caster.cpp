#include "recorder/ray_caster.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>

#include "geometry/errors.h"
#include "geometry/kinematics.h"

namespace cellplan::recorder {
namespace {

// Exact predicates: with plain doubles a ray through the edge two triangles share can miss both
// and see what lies behind (the diagonal of a box's face, at every pixel on it). The depth is then
// solved against the nearest triangle's plane in Eigen.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangles = std::vector<Kernel::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Triangles::const_iterator>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Kernel::Point_3 point(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

struct RayCaster::Tree {
  Triangles triangles;
  std::vector<int> surface_of;           // per triangle
  std::vector<Eigen::Vector3d> normals;  // per triangle, unit
  std::vector<Eigen::Vector3d> corners;  // one corner per triangle, on its plane
  AabbTree tree;
};

geometry::TriangleMesh transformed(const geometry::TriangleMesh& mesh, const geometry::Pose& T) {
  geometry::TriangleMesh out = mesh;
  for (auto& v : out.vertices) v = T * v;
  return out;
}

std::vector<Surface> robotSurfaces(const geometry::RobotModel& robot, const Eigen::VectorXd& q) {
  geometry::KinematicsData kinematics(robot);
  geometry::forwardKinematics(robot, q, kinematics);
  std::vector<Surface> surfaces;
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const geometry::Link& link = robot.links()[l];
    if (link.collision.empty()) continue;
    Surface surface{link.name, {}};
    for (const geometry::PlacedShape& shape : link.collision) {
      const geometry::TriangleMesh mesh =
          transformed(geometry::triangulated(shape.geometry), kinematics.linkPoses()[l] * shape.pose);
      const int base = static_cast<int>(surface.mesh.vertices.size());
      surface.mesh.vertices.insert(surface.mesh.vertices.end(), mesh.vertices.begin(), mesh.vertices.end());
      for (const Eigen::Vector3i& t : mesh.triangles)
        surface.mesh.triangles.push_back(t + Eigen::Vector3i::Constant(base));
    }
    surfaces.push_back(std::move(surface));
  }
  return surfaces;
}

RayCaster::RayCaster(const std::vector<Surface>& surfaces) : tree_(std::make_unique<Tree>()) {
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    const geometry::TriangleMesh& mesh = surfaces[s].mesh;
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Eigen::Vector3d& a = mesh.vertices[t[0]];
      const Eigen::Vector3d& b = mesh.vertices[t[1]];
      const Eigen::Vector3d& c = mesh.vertices[t[2]];
      const Eigen::Vector3d normal = (b - a).cross(c - a);
      if (normal.norm() < 1e-15) continue;  // degenerate: no plane to hit
      tree_->triangles.emplace_back(point(a), point(b), point(c));
      tree_->surface_of.push_back(static_cast<int>(s));
      tree_->normals.push_back(normal.normalized());
      tree_->corners.push_back(a);
    }
  }
  if (tree_->triangles.empty()) throw geometry::InputError("nothing to render: the cell and objects have no triangles");
  tree_->tree.insert(tree_->triangles.cbegin(), tree_->triangles.cend());
  tree_->tree.build();  // now, not lazily on the first ray: render() may run on several threads
}

RayCaster::~RayCaster() = default;
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;

TrueView RayCaster::render(const CameraIntrinsics& camera, const geometry::Pose& T_world_camera) const {
  TrueView view{DepthImage(camera.width, camera.height, 0.0), Image<double>(camera.width, camera.height, 0.0),
                Image<int>(camera.width, camera.height, kNoSurface)};
  const Eigen::Vector3d origin = T_world_camera.translation();
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d direction = T_world_camera.linear() * camera.rayThrough(u, v);  // camera z = 1
      const auto hit = tree_->tree.first_intersected_primitive(Kernel::Ray_3(point(origin), point(origin + direction)));
      if (!hit) continue;
      const auto index = static_cast<std::size_t>(*hit - tree_->triangles.cbegin());
      const Eigen::Vector3d& normal = tree_->normals[index];
      const double along = normal.dot(direction);
      if (along == 0.0) continue;  // the ray lies in the triangle's plane: seen edge-on
      // The hit is origin + t * direction, and direction has camera z = 1: t is the depth.
      view.depth.at(u, v) = normal.dot(tree_->corners[index] - origin) / along;
      view.cos_incidence.at(u, v) = std::abs(along) / direction.norm();
      view.surface.at(u, v) = tree_->surface_of[index];
    }
  }
  return view;
}

}  // namespace cellplan::recorder
