#pragma once
// The collision world's FCL side, shared by the discrete checks (collision_world.cpp) and the
// segment check (segment_check.cpp). Private to the geometry module.

#include <fcl/fcl.h>

#include <limits>
#include <memory>
#include <unordered_map>
#include <vector>

#include "fcl_shapes.h"
#include "geometry/collision_world.h"
#include "geometry/motion_bound.h"

namespace cellplan::geometry {

using ObjectPtr = std::unique_ptr<fcl::CollisionObjectd>;

// Environment objects carry their index in userData; robot and movable objects carry none.
inline constexpr std::size_t kNoOwner = std::numeric_limits<std::size_t>::max();

struct RobotShape {
  LinkId link;
  FclShape shape;
};

struct CollisionWorld::Impl {
  explicit Impl(const RobotModel& robot) : bound(robot) {}
  std::vector<RobotShape> robot_shapes;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> self_pairs;  // indices into robot_shapes
  std::vector<ObjectPtr> environment_shapes;
  std::vector<std::size_t> environment_owner;  // environment shape -> EnvironmentObject index
  fcl::AABBd environment_box;                  // around all of them
  std::unique_ptr<fcl::BroadPhaseCollisionManagerd> environment_tree;
  // How far the robot's shapes can move over a segment (motion_bound.h): each shape's points in
  // the root frame, and each self pair's relative to each other.
  MotionBound bound;
  std::vector<Eigen::VectorXd> shape_weights;      // per robot_shapes entry
  std::vector<Eigen::VectorXd> self_pair_weights;  // per self_pairs entry
};

struct CollisionData::Impl {
  explicit Impl(const RobotModel& model) : kinematics(model) {}
  KinematicsData kinematics;
  std::vector<ObjectPtr> robot_objects;  // one per CollisionWorld::Impl::robot_shapes entry
  // FCL objects of movable objects' shapes, made once per shape: making one walks the whole mesh.
  // A shape used twice in one query (the same object held and resting) gets one object per use.
  std::unordered_map<const fcl::CollisionGeometryd*, std::vector<ObjectPtr>> movable_objects;
  fcl::CollisionObjectd& movable(const std::shared_ptr<fcl::CollisionGeometryd>& geometry, std::size_t use) {
    auto& objects = movable_objects[geometry.get()];
    while (objects.size() <= use) objects.push_back(std::make_unique<fcl::CollisionObjectd>(geometry));
    return *objects[use];
  }
};

inline void place(fcl::CollisionObjectd& object, const Pose& T) {
  object.setTransform(toFcl(T));
  object.computeAABB();
}

// One query's placed bodies: the robot's (in CollisionData) and the movable objects' (here), at a
// configuration; place() moves them all to another.
class Query {
 public:
  Query(const CollisionWorld& world, CollisionData& data, const std::vector<MovableObject>& objects);
  Query(const CollisionWorld& world, CollisionData& data, const Eigen::VectorXd& q,
        const std::vector<MovableObject>& objects)
      : Query(world, data, objects) {
    place(q);
  }
  void place(const Eigen::VectorXd& q);

  // A movable object's shape: checked against the robot where it is, against the cell raised by
  // the object's support_contact (what it may sink into the top of what is below it).
  struct Placed {
    std::size_t owner;  // index into the query's objects
    const FclShape* shape;
    fcl::CollisionObjectd* object;        // owned by CollisionData
    fcl::CollisionObjectd* against_cell;  // the same object, or its raised copy
  };
  const std::vector<Placed>& movable() const { return movable_; }
  const std::vector<ObjectPtr>& robotObjects() const { return d_.robot_objects; }
  const std::vector<MovableObject>& objects() const { return objects_; }
  // Whether a movable shape is checked against robot shape i (not its own link, not a link that
  // may touch it).
  bool checksAgainstLink(const Placed& m, std::size_t robot_shape) const;

  // Calls visit(object_a, object_b, name_a, name_b) for every pair the request checks, in the
  // order self, robot-environment, object-robot, object-environment; stops when visit returns true.
  template <class Visit>
  void forEachPair(const CollisionRequest& request, Visit&& visit);

  // Robot and object shapes against the environment through its bounding-volume tree.
  bool environmentCollision(const CollisionRequest& request, CollisionResult& result);

  const std::string& linkName(std::size_t shape) const { return world_.robot().link(w_.robot_shapes[shape].link).name; }
  const std::string& environmentName(std::size_t shape) const {
    return world_.environment()[w_.environment_owner[shape]].name;
  }

 private:
  const CollisionWorld& world_;
  const CollisionWorld::Impl& w_;
  CollisionData::Impl& d_;
  const std::vector<MovableObject>& objects_;
  std::vector<Placed> movable_;
};

template <class Visit>
void Query::forEachPair(const CollisionRequest& request, Visit&& visit) {
  if (request.self) {
    for (const auto& [i, j] : w_.self_pairs) {
      if (visit(*d_.robot_objects[i], *d_.robot_objects[j], linkName(i), linkName(j))) return;
    }
  }
  if (request.environment) {
    for (std::size_t i = 0; i < d_.robot_objects.size(); ++i) {
      for (std::size_t e = 0; e < w_.environment_shapes.size(); ++e) {
        if (visit(*d_.robot_objects[i], *w_.environment_shapes[e], linkName(i), environmentName(e))) return;
      }
    }
  }
  for (const auto& m : movable_) {
    const MovableObject& object = objects_[m.owner];
    for (std::size_t i = 0; i < d_.robot_objects.size(); ++i) {
      if (!checksAgainstLink(m, i)) continue;
      if (visit(*m.object, *d_.robot_objects[i], object.name, linkName(i))) return;
    }
    if (request.environment && object.check_environment) {
      for (std::size_t e = 0; e < w_.environment_shapes.size(); ++e) {
        if (visit(*m.against_cell, *w_.environment_shapes[e], object.name, environmentName(e))) return;
      }
    }
  }
}

}  // namespace cellplan::geometry
