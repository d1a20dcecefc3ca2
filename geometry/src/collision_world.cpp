#include "geometry/collision_world.h"

#include <fcl/fcl.h>

#include <algorithm>
#include <limits>
#include <unordered_map>

#include "collision_impl.h"

namespace cellplan::geometry {
namespace {

bool collide(fcl::CollisionObjectd& a, fcl::CollisionObjectd& b) {
  if (!a.getAABB().overlap(b.getAABB())) return false;
  static const fcl::CollisionRequestd request;  // one contact suffices; no contact points needed
  fcl::CollisionResultd result;
  fcl::collide(&a, &b, request, result);
  return result.isCollision();
}

// The world box of a shape from its local box (computed once, when the geometry was made).
fcl::AABBd worldBox(const fcl::CollisionGeometryd& geometry, const fcl::Transform3d& T) {
  fcl::AABBd box;
  fcl::computeBV(fcl::Boxd(geometry.aabb_local.max_ - geometry.aabb_local.min_),
                 T * Eigen::Translation3d(geometry.aabb_local.center()), box);
  return box;
}

}  // namespace

CollisionWorld::CollisionWorld(std::shared_ptr<const RobotModel> robot, std::vector<EnvironmentObject> environment)
    : robot_(std::move(robot)), environment_(std::move(environment)) {
  const RobotModel& model = *robot_;
  auto impl = std::make_shared<Impl>(model);
  for (std::size_t l = 0; l < model.links().size(); ++l) {
    const LinkId link(static_cast<std::uint32_t>(l));
    for (const auto& s : model.link(link).collision) {
      impl->robot_shapes.push_back({link, toFclShape(s)});
      impl->shape_weights.push_back(impl->bound.weights(link, reachFromOrigin(s)));
    }
  }
  const auto reach = [&](const RobotShape& s) { return s.shape.centre.norm() + s.shape.radius; };
  for (std::uint32_t i = 0; i < impl->robot_shapes.size(); ++i) {
    for (std::uint32_t j = i + 1; j < impl->robot_shapes.size(); ++j) {
      const RobotShape &a = impl->robot_shapes[i], &b = impl->robot_shapes[j];
      if (a.link == b.link || model.isSelfCollisionAllowed(a.link, b.link)) continue;
      impl->self_pairs.emplace_back(i, j);
      impl->self_pair_weights.push_back(impl->bound.relativeWeights(a.link, reach(a), b.link, reach(b)));
    }
  }
  impl->environment_tree = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
  for (std::size_t o = 0; o < environment_.size(); ++o) {
    for (const auto& s : environment_[o].shapes) {
      impl->environment_owner.push_back(o);
      auto object = std::make_unique<fcl::CollisionObjectd>(toFcl(s.geometry), toFcl(s.pose));
      object->computeAABB();
      impl->environment_shapes.push_back(std::move(object));
    }
  }
  // userData points into environment_owner, so it is set once that vector is complete.
  for (std::size_t k = 0; k < impl->environment_shapes.size(); ++k) {
    impl->environment_shapes[k]->setUserData(&impl->environment_owner[k]);
    impl->environment_tree->registerObject(impl->environment_shapes[k].get());
  }
  impl->environment_tree->setup();
  for (const auto& o : impl->environment_shapes) impl->environment_box += o->getAABB();
  impl_ = std::move(impl);
}

std::size_t CollisionWorld::checkedSelfPairs() const {
  std::vector<std::pair<LinkId, LinkId>> links;
  for (const auto& [i, j] : impl_->self_pairs)
    links.emplace_back(impl_->robot_shapes[i].link, impl_->robot_shapes[j].link);
  std::sort(links.begin(), links.end());
  return static_cast<std::size_t>(std::unique(links.begin(), links.end()) - links.begin());
}

const MotionBound& CollisionWorld::motionBound() const { return impl_->bound; }

CollisionData::CollisionData(const CollisionWorld& world) : impl_(std::make_unique<Impl>(world.robot())) {
  for (const auto& s : world.impl().robot_shapes) {
    impl_->robot_objects.push_back(std::make_unique<fcl::CollisionObjectd>(s.shape.geometry));
  }
}
CollisionData::~CollisionData() = default;
CollisionData::CollisionData(CollisionData&&) noexcept = default;
CollisionData& CollisionData::operator=(CollisionData&&) noexcept = default;
const KinematicsData& CollisionData::kinematics() const { return impl_->kinematics; }

Query::Query(const CollisionWorld& world, CollisionData& data, const std::vector<MovableObject>& objects)
    : world_(world), w_(world.impl()), d_(data.impl()), objects_(objects) {
  std::unordered_map<const fcl::CollisionGeometryd*, std::size_t> uses;
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const MovableObject& m = objects[o];
    const bool raised = m.check_environment && m.support_contact > 0.0;
    for (const auto& s : m.geometry.impl().shapes) {
      fcl::CollisionObjectd* placed = &d_.movable(s.geometry, uses[s.geometry.get()]++);
      fcl::CollisionObjectd* against_cell = raised ? &d_.movable(s.geometry, uses[s.geometry.get()]++) : placed;
      movable_.push_back({o, &s, placed, against_cell});
    }
  }
}

void Query::place(const Eigen::VectorXd& q) {
  forwardKinematics(world_.robot(), q, d_.kinematics);
  for (std::size_t i = 0; i < w_.robot_shapes.size(); ++i) {
    const RobotShape& s = w_.robot_shapes[i];
    geometry::place(*d_.robot_objects[i], d_.kinematics.linkPose(s.link) * s.shape.T_owner_shape);
  }
  for (const Placed& p : movable_) {
    const MovableObject& m = objects_[p.owner];
    const Pose T_world_shape =
        (m.attached_to ? d_.kinematics.linkPose(*m.attached_to) * m.pose : m.pose) * p.shape->T_owner_shape;
    geometry::place(*p.object, T_world_shape);
    if (p.against_cell != p.object) {
      Pose raised = T_world_shape;
      raised.translation().z() += m.support_contact;
      geometry::place(*p.against_cell, raised);
    }
  }
}

bool Query::checksAgainstLink(const Placed& m, std::size_t robot_shape) const {
  const MovableObject& object = objects_[m.owner];
  const LinkId link = w_.robot_shapes[robot_shape].link;
  if (object.attached_to == link) return false;
  return std::find(object.touching_links.begin(), object.touching_links.end(), link) == object.touching_links.end();
}

bool Query::environmentCollision(const CollisionRequest& request, CollisionResult& result) {
  struct Hit {
    const CollisionRequest* request;
    bool any = false;
    std::vector<std::size_t> owners;
  };
  auto callback = [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
    auto* hit = static_cast<Hit*>(data);
    fcl::CollisionResultd r;
    fcl::collide(a, b, fcl::CollisionRequestd(), r);
    if (!r.isCollision()) return false;
    const auto* owner = static_cast<const std::size_t*>(a->getUserData() ? a->getUserData() : b->getUserData());
    hit->owners.push_back(*owner);
    hit->any = true;
    return !hit->request->all_pairs;
  };
  auto query = [&](fcl::CollisionObjectd& object, const std::string& name) {
    Hit hit{&request, false, {}};
    w_.environment_tree->collide(&object, &hit, callback);
    std::sort(hit.owners.begin(), hit.owners.end());
    hit.owners.erase(std::unique(hit.owners.begin(), hit.owners.end()), hit.owners.end());
    for (std::size_t o : hit.owners) result.pairs.push_back({name, world_.environment()[o].name});
    result.collision = result.collision || hit.any;
    return hit.any && !request.all_pairs;
  };
  for (std::size_t i = 0; i < d_.robot_objects.size(); ++i) {
    if (query(*d_.robot_objects[i], linkName(i))) return true;
  }
  for (const auto& m : movable_) {
    if (objects_[m.owner].check_environment && query(*m.against_cell, objects_[m.owner].name)) return true;
  }
  return false;
}

namespace {

void addPair(CollisionResult& result, const std::string& a, const std::string& b) {
  for (const auto& p : result.pairs) {
    if ((p.body_a == a && p.body_b == b) || (p.body_a == b && p.body_b == a)) return;
  }
  result.pairs.push_back({a, b});
}

}  // namespace

CollisionResult checkCollision(const CollisionWorld& world, CollisionData& data, const Eigen::VectorXd& q,
                               const std::vector<MovableObject>& objects, const CollisionRequest& request) {
  Query query(world, data, q, objects);
  CollisionResult result;
  // Pairs among robot links and movable objects are few and checked directly; the environment
  // can be large and goes through its bounding-volume tree.
  CollisionRequest direct = request;
  direct.environment = false;
  query.forEachPair(
      direct, [&](fcl::CollisionObjectd& a, fcl::CollisionObjectd& b, const std::string& na, const std::string& nb) {
        if (!collide(a, b)) return false;
        result.collision = true;
        addPair(result, na, nb);
        return !request.all_pairs;
      });
  if (result.collision && !request.all_pairs) return result;
  if (request.environment) query.environmentCollision(request, result);
  return result;
}

DistanceResult distance(const CollisionWorld& world, CollisionData& data, const Eigen::VectorXd& q,
                        const std::vector<MovableObject>& objects, const CollisionRequest& request) {
  DistanceResult best;
  best.distance = std::numeric_limits<double>::infinity();
  Query query(world, data, q, objects);
  const fcl::DistanceRequestd distance_request;
  query.forEachPair(
      request, [&](fcl::CollisionObjectd& a, fcl::CollisionObjectd& b, const std::string& na, const std::string& nb) {
        fcl::DistanceResultd r;
        fcl::distance(&a, &b, distance_request, r);
        // FCL reports a negative or zero distance for touching shapes; in collision is in collision.
        const double d = collide(a, b) ? std::min(0.0, r.min_distance) : r.min_distance;
        if (d < best.distance) best = {d, na, nb};
        return false;
      });
  return best;
}

bool collidesWithEnvironment(const CollisionWorld& world, const MovableObject& object) {
  auto callback = [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* hit) {
    fcl::CollisionResultd r;
    fcl::collide(a, b, fcl::CollisionRequestd(), r);
    *static_cast<bool*>(hit) = r.isCollision();
    return r.isCollision();
  };
  for (const auto& s : object.geometry.impl().shapes) {
    const fcl::Transform3d T = toFcl(object.pose * s.T_owner_shape);
    const fcl::AABBd box = worldBox(*s.geometry, T);
    // Most placements are nowhere near an obstacle: a look at the boxes settles those.
    if (!box.overlap(world.impl().environment_box)) continue;
    const bool near = std::any_of(world.impl().environment_shapes.begin(), world.impl().environment_shapes.end(),
                                  [&](const ObjectPtr& o) { return o->getAABB().overlap(box); });
    if (!near) continue;
    fcl::CollisionObjectd placed(s.geometry, T);
    bool hit = false;
    world.impl().environment_tree->collide(&placed, &hit, callback);
    if (hit) return true;
  }
  return false;
}

bool collide(const CollisionGeometry& a, const Pose& T_world_a, const CollisionGeometry& b, const Pose& T_world_b) {
  // Geometry-level FCL calls: no CollisionObject, whose making walks the whole mesh each time.
  static const fcl::CollisionRequestd request;
  for (const auto& sa : a.impl().shapes) {
    const fcl::Transform3d ta = toFcl(T_world_a * sa.T_owner_shape);
    const fcl::AABBd box_a = worldBox(*sa.geometry, ta);
    for (const auto& sb : b.impl().shapes) {
      const fcl::Transform3d tb = toFcl(T_world_b * sb.T_owner_shape);
      if (!box_a.overlap(worldBox(*sb.geometry, tb))) continue;
      fcl::CollisionResultd result;
      fcl::collide(sa.geometry.get(), ta, sb.geometry.get(), tb, request, result);
      if (result.isCollision()) return true;
    }
  }
  return false;
}

}  // namespace cellplan::geometry
