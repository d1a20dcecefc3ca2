#pragma once
// The last check a motion passes before it leaves the program for a robot, or for a file that a
// robot plays: every route (a controller, the dry run, .pos and trajectory.json export) goes
// through it, so that no path can skip a collision or limit check.
//
// What is checked is the motion as the controller will execute it, not as it was planned: the
// timed path's points every sample period (what the executor sends and the .pos files hold),
// joined by the controller's interpolation, which moves each joint from point to point along
// the straight joint-space segment between them. Those chords cut the corners of the planned
// path, so they are checked themselves: every point within the joint limits, every segment within
// the velocity limits (the mean speed over it, what the controller refuses), and every segment
// proved free of self-collision and, when the cell is known, of collision with it
// (geometry/segment_check.h: a bound, not a sample).
//
// When the plan says what object it handles (Plan::object), checkPlan follows it as the plan moves
// it (ObjectCarry), and checks that the fingers do what the plan says of it:
// - resting, it is an obstacle to every link (but the hands closing on it or opening off it in a
//   grasp or release); in a hand, it moves with the hand and must touch neither the robot (but
//   the hands holding it) nor the cell. Wherever it is, it may sink into the top of what is below
//   it by geometry::kContactTolerance (1 mm) and no deeper: contact with a support, modelled on the
//   scene's geometry, not an exclusion zone around the plan's own poses;
// - a hand that takes it closes on it: each of its fingers within kGripReach of the object; while
//   it holds it, it opens no wider than it closed (by kGripTolerance): a hand that opens while
//   holding lets go, which only a release step may do;
// - a release that leaves it in no hand leaves it supported: resting on a support surface of the
//   scene within the contact tolerance, on a face whose contact points surround its centre of mass
//   (a stable pose); an object let go in the air, tilted or beside its support is refused;
// - while both hands hold it (taken by both at once, or the second hand closed on it), the two
//   TCPs keep the relative pose they start each step with, within planning::kChainPositionLimit
//   and kChainAngleLimit (1 mm, 0.5 deg), checked every kChainStep of the fastest point's travel.
// Before any motion is checked, the plan is checked whole: each step starts where the one before
// it ended, within kContinuity.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "execution/time_parameterization.h"
#include "geometry/collision_world.h"
#include "geometry/robot_model.h"
#include "geometry/scene.h"
#include "planning/plan.h"

namespace cellplan::execution {

inline constexpr double kContinuity = 1e-4;     // rad (m for the fingers) between one step's end and the next's start
inline constexpr double kGripTolerance = 1e-3;  // m of hand opening
inline constexpr double kGripReach = 2e-3;      // m a finger closed on the object may stand off it
inline constexpr double kChainStep = 1e-4;      // m of the fastest point between two checks of a closed chain

// The points a controller is sent for a timed path: every sample_period, every waypoint and the last point,
// each with the duration of the segment that ends there (the first point is where it starts,
// with 0). Segments of no duration are dropped: a controller refuses them.
std::vector<std::pair<double, Eigen::VectorXd>> executedPoints(const TimedPath& path, double sample_period);

// The points a route sends for a timed path, in executedPoints' form: how the motion checks see
// the motion as each route (the controller's commands, a .pos pattern) will execute it.
using Sampling = std::function<std::vector<std::pair<double, Eigen::VectorXd>>(const TimedPath&)>;
Sampling executedSampling(double sample_period);  // executedPoints every sample_period

class MotionChecker {
 public:
  // scene: the cell's obstacles and support surfaces; null for a robot alone (self-collision and
  // limits only). object: the object a plan handles; null: none known. Throws InputError for a
  // bad mesh.
  MotionChecker(std::shared_ptr<const geometry::RobotModel> robot, const geometry::Scene* scene,
                const planning::Plan::Object* object = nullptr);
  // For a plan: its own scene and object (Plan::scene, Plan::object) when it names them. Throws
  // InputError when they cannot be read.
  static MotionChecker forPlan(std::shared_ptr<const geometry::RobotModel> robot, const planning::Plan& plan);

  const geometry::RobotModel& robot() const { return world_->robot(); }
  std::shared_ptr<const geometry::RobotModel> robotPtr() const { return robot_; }
  bool checksCell() const { return checks_cell_; }
  bool checksObject() const { return object_ != nullptr; }
  // m of the fastest point (robot or held object): when set, every chord is sampled this finely
  // with exact collision tests instead of proved free: the independent replay that checks the
  // proof (tests, scripts/replay_seeds.sh), never a route to a robot.
  std::optional<double> replay_step;

  // The robot alone (and the cell). Throws ControllerError (kLimit, kCollision) naming the time,
  // the joint or the bodies. Returns the number of configurations placed.
  std::size_t check(const TimedPath& path, double sample_period) const;
  // The same for the points a route sends (sampling's form).
  std::size_t check(const std::vector<std::pair<double, Eigen::VectorXd>>& points) const;
  // A motion that runs in place of step `step` of the plan (the way back onto it from where the
  // robot stands, when resuming), with the object as it is during that step.
  std::size_t checkInStep(const planning::Plan& plan, std::size_t step, const TimedPath& path,
                          double sample_period) const;

  struct Object;   // the object's collision geometry, model and name
  struct Holding;  // where the object is during one step (see motion_check.cpp)

 private:
  std::size_t check(const std::vector<std::pair<double, Eigen::VectorXd>>& points, const Holding* holding) const;
  friend class PlanWalk;
  friend std::size_t checkPlan(const MotionChecker&, const planning::Plan&, const TimingLimits&, const Sampling&,
                               std::size_t, std::size_t*);
  std::shared_ptr<const geometry::RobotModel> robot_;
  std::shared_ptr<const geometry::CollisionWorld> world_;
  std::shared_ptr<const Object> object_;
  std::vector<geometry::SupportSurface> supports_;
  bool checks_cell_ = false;
};

// Every step of the plan from `first` on, timed with `limits`, as check() does, after the plan's
// continuity and (with an object) its grasps and releases. Throws ControllerError whose message
// starts with "step N (kind): ", N also in *failed when given. Returns the configurations placed.
std::size_t checkPlan(const MotionChecker& checker, const planning::Plan& plan, const TimingLimits& limits,
                      double sample_period, std::size_t first = 0, std::size_t* failed = nullptr);
// The same, each step sent as `sampling` gives its points.
std::size_t checkPlan(const MotionChecker& checker, const planning::Plan& plan, const TimingLimits& limits,
                      const Sampling& sampling, std::size_t first = 0, std::size_t* failed = nullptr);

}  // namespace cellplan::execution
