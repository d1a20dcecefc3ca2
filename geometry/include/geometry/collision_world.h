#pragma once
// Collision checking of the robot against itself, the cell (environment) and the object it
// handles. A CollisionWorld is built once and shared read-only; each thread queries it through its
// own CollisionData. FCL does the geometry; its types stay in src/.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geometry/kinematics.h"
#include "geometry/motion_bound.h"
#include "geometry/robot_model.h"
#include "geometry/shape.h"

namespace cellplan::geometry {

// Compiled collision shapes (bounding-volume trees for meshes), built once and shared.
class CollisionGeometry {
 public:
  explicit CollisionGeometry(const std::vector<PlacedShape>& shapes);  // shapes in the owner's frame
  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;
};

// A static part of the cell: table, cage, wall. Shapes are placed in the world (root) frame.
struct EnvironmentObject {
  std::string name;
  std::vector<PlacedShape> shapes;
};

// How deep an object may sink into the top of what is below it and still be in contact, not in
// collision: resting on its support, lifted off it or lowered onto it. A modelled state, the
// same wherever the object is: a stated tolerance on the scene's geometry, not a zone around
// poses a plan names.
inline constexpr double kContactTolerance = 1e-3;  // m

// An object for one query: the object held in a hand, or resting at its placement.
struct MovableObject {
  std::string name;
  CollisionGeometry geometry;
  std::optional<LinkId> attached_to;   // moves with this link; none: fixed in the world
  Pose pose = Pose::Identity();        // T_link_object when attached, else T_world_object
  std::vector<LinkId> touching_links;  // links that may touch it (the holding fingers, palm)
  bool check_environment = true;       // false: the cell is not its concern (a copy checks it)
  // m it may sink into the top of what is below it (along the world's z, up): the cell is
  // checked against the object raised by this much. 0: no contact at all.
  double support_contact = 0.0;
};

struct CollisionRequest {
  bool self = true;
  bool environment = true;
  bool all_pairs = false;  // false: stop at the first colliding pair
};

struct CollidingPair {
  std::string body_a;  // link, environment object or movable object name
  std::string body_b;
};

struct CollisionResult {
  bool collision = false;
  std::vector<CollidingPair> pairs;
};

struct DistanceResult {
  double distance = 0.0;  // smallest distance over the checked pairs; <= 0 when in collision
  std::string body_a;
  std::string body_b;
};

class CollisionWorld {
 public:
  // The robot's allowed self-collision pairs come from the model (its self-collision matrix).
  CollisionWorld(std::shared_ptr<const RobotModel> robot, std::vector<EnvironmentObject> environment);

  const RobotModel& robot() const { return *robot_; }
  const std::vector<EnvironmentObject>& environment() const { return environment_; }
  // Link pairs whose shapes are checked against each other (not allowed to touch).
  std::size_t checkedSelfPairs() const;
  // How far the robot's shapes can move over a segment (motion_bound.h).
  const MotionBound& motionBound() const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const RobotModel> robot_;
  std::vector<EnvironmentObject> environment_;
  std::shared_ptr<const Impl> impl_;
};

// Scratch space of collision queries: placed copies of the robot's shapes. One per thread.
class CollisionData {
 public:
  explicit CollisionData(const CollisionWorld& world);
  ~CollisionData();
  CollisionData(CollisionData&&) noexcept;
  CollisionData& operator=(CollisionData&&) noexcept;

  // Link poses of the last query's configuration.
  const KinematicsData& kinematics() const;
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

CollisionResult checkCollision(const CollisionWorld& world, CollisionData& data, const Eigen::VectorXd& q,
                               const std::vector<MovableObject>& objects = {}, const CollisionRequest& request = {});

DistanceResult distance(const CollisionWorld& world, CollisionData& data, const Eigen::VectorXd& q,
                        const std::vector<MovableObject>& objects = {}, const CollisionRequest& request = {});

// An object fixed in the world (attached_to empty) against the environment alone, e.g. a placement.
bool collidesWithEnvironment(const CollisionWorld& world, const MovableObject& object);

// Two shape sets, each placed in the world.
bool collide(const CollisionGeometry& a, const Pose& T_world_a, const CollisionGeometry& b, const Pose& T_world_b);

}  // namespace cellplan::geometry
