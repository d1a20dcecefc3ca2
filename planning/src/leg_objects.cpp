#include "planning/leg_objects.h"

#include "planning/edge_planner.h"
#include "planning/grasp_reachability.h"

namespace cellplan::planning {
namespace {

// The object's mesh grown by `margin` on each side of its bounding box (scaled about the box's
// centre, axis by axis): exact for boxes, a close bound for the rest.
ObjectModel grown(const ObjectModel& object, double margin) {
  ObjectModel g = object;
  auto mesh = std::make_shared<geometry::TriangleMesh>(object.collisionMesh());
  Eigen::Vector3d lo = mesh->vertices.front(), hi = lo;
  for (const auto& v : mesh->vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Eigen::Vector3d centre = 0.5 * (lo + hi), size = (hi - lo).cwiseMax(Eigen::Vector3d::Constant(1e-6));
  const Eigen::Vector3d scale = (size + Eigen::Vector3d::Constant(2 * margin)).cwiseQuotient(size);
  for (auto& v : mesh->vertices) v = centre + (v - centre).cwiseProduct(scale);
  g.mesh = mesh;
  g.hull = *mesh;
  g.mass_from_hull = false;
  return g;
}

}  // namespace

LegObjects::LegObjects(const geometry::CollisionWorld& world, const ObjectModel& object)
    : object_(object),
      geometry_(collisionGeometry(object)),
      clearance_geometry_(collisionGeometry(grown(object, kCarryClearance))) {
  const geometry::RobotModel& robot = world.robot();
  for (std::size_t i = 0; i < robot.links().size(); ++i)
    robot_links_.push_back(geometry::LinkId(static_cast<std::uint32_t>(i)));
  for (const auto& arm : robot.arms()) hands_.push_back(handModel(robot, arm));
}

std::vector<geometry::MovableObject> LegObjects::of(const ManipulationGraph& graph, const Leg& l) const {
  if (l.object == LegObject::kResting)
    return {{object_.name, geometry_, std::nullopt, graph.place(l.place).placement.T_world_object, {}, false}};
  geometry::MovableObject m =
      heldObject(object_, geometry_, hands_[static_cast<std::size_t>(l.holder)], l.T_object_tcp);
  // Still on (or just off) its support, it may touch the top of what it stands on within the
  // contact tolerance, and nothing deeper: the cell is checked against it raised by that much.
  m.check_environment = true;
  m.support_contact = geometry::kContactTolerance;
  if (l.touching >= 0) {
    const auto& other = hands_[static_cast<std::size_t>(l.touching)].links;
    m.touching_links.insert(m.touching_links.end(), other.begin(), other.end());
  }
  if (l.object != LegObject::kHeld) return {m};
  // Carried: against the robot as it is, against the cell with the clearance (the grown copy
  // may touch every robot link, it is there for the cell alone).
  geometry::MovableObject margin = m;
  margin.geometry = clearance_geometry_;
  margin.touching_links = robot_links_;
  m.check_environment = false;
  return {m, margin};
}

}  // namespace cellplan::planning
