#include "execution/motion_check.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "execution/command_check.h"
#include "execution/controller.h"
#include "geometry/errors.h"
#include "geometry/kinematics.h"
#include "geometry/segment_check.h"
#include "planning/closed_chain.h"
#include "planning/hand_model.h"
#include "planning/object_carry.h"
#include "planning/object_model.h"
#include "planning/support_check.h"

namespace cellplan::execution {

std::vector<std::pair<double, Eigen::VectorXd>> executedPoints(const TimedPath& path, double sample_period) {
  std::vector<std::pair<double, Eigen::VectorXd>> points;
  if (path.waypoints().empty()) return points;
  // Every sample period, and every waypoint: the controller moves in straight lines between the
  // points it is sent, so a pair of samples on either side of a waypoint would cut its corner,
  // off the segments the planner checked.
  std::vector<double> times;
  const double duration = path.duration();
  const int n = std::max(1, static_cast<int>(std::ceil(duration / sample_period)));
  for (int k = 0; k <= n; ++k) times.push_back(std::min(duration, k * sample_period));
  times.insert(times.end(), path.waypointTimes().begin(), path.waypointTimes().end());
  std::sort(times.begin(), times.end());
  Eigen::VectorXd q;
  double last = 0.0;
  path.evaluate(0.0, q);
  points.emplace_back(0.0, q);
  for (double t : times) {
    if (t - last < 1e-6) continue;  // the same instant (a waypoint on the sampling grid)
    path.evaluate(t, q);
    points.emplace_back(t - last, q);
    last = t;
  }
  return points;
}

Sampling executedSampling(double sample_period) {
  return [sample_period](const TimedPath& path) { return executedPoints(path, sample_period); };
}

struct MotionChecker::Object {
  planning::ObjectModel model;
  geometry::CollisionGeometry geometry;
  geometry::Pose initial;
  // Each arm's fingers (the links its hand joints move), grown by kGripReach: a hand that closes
  // on the object comes that near it with each of them.
  std::map<std::string, std::vector<std::pair<geometry::LinkId, geometry::CollisionGeometry>>> fingers;
};

// The object during one step: its collision object (resting in the world, or attached to the
// holding hand's TCP).
struct MotionChecker::Holding {
  geometry::MovableObject object;
  // Both hands on it: the arms and the relative pose of their TCPs they keep (a closed chain).
  const geometry::Arm* first = nullptr;
  const geometry::Arm* second = nullptr;
  geometry::Pose T_first_second = geometry::Pose::Identity();
};

namespace {

// A link's shapes grown by `by` on every side (a mesh as it is: no finger of ours is one).
geometry::CollisionGeometry grown(const std::vector<geometry::PlacedShape>& shapes, double by) {
  std::vector<geometry::PlacedShape> out;
  for (geometry::PlacedShape s : shapes) {
    std::visit(
        [by](auto& g) {
          using T = std::decay_t<decltype(g)>;
          if constexpr (std::is_same_v<T, geometry::Box>) {
            g.size += Eigen::Vector3d::Constant(2 * by);
          } else if constexpr (std::is_same_v<T, geometry::Sphere>) {
            g.radius += by;
          } else if constexpr (std::is_same_v<T, geometry::Cylinder> || std::is_same_v<T, geometry::Capsule>) {
            g.radius += by, g.length += 2 * by;
          }
        },
        s.geometry);
    out.push_back(std::move(s));
  }
  return geometry::CollisionGeometry(out);
}

// The links a hand's joints move: its fingers.
std::vector<geometry::LinkId> fingerLinks(const geometry::RobotModel& robot, const geometry::Arm& arm) {
  const auto& variables = robot.groups()[*arm.hand].variables;
  std::vector<geometry::LinkId> links;
  for (const auto& joint : robot.joints()) {
    const std::optional<int> v = joint.variable ? joint.variable
                                 : joint.mimic  ? robot.joint(joint.mimic->source).variable
                                                : std::nullopt;
    if (v && std::find(variables.begin(), variables.end(), *v) != variables.end()) links.push_back(joint.child);
  }
  return links;
}

}  // namespace

MotionChecker::MotionChecker(std::shared_ptr<const geometry::RobotModel> robot, const geometry::Scene* scene,
                             const planning::Plan::Object* object)
    : robot_(std::move(robot)),
      world_(std::make_shared<const geometry::CollisionWorld>(
          robot_, scene ? geometry::environmentOf(*scene) : std::vector<geometry::EnvironmentObject>{})),
      checks_cell_(scene != nullptr) {
  if (scene) supports_ = scene->support_surfaces;
  if (object) {
    planning::ObjectOptions options;
    options.scale = object->scale;
    planning::ObjectModel model = planning::loadObject(object->mesh, options);
    auto o = std::make_shared<Object>(Object{model, planning::collisionGeometry(model), object->initial, {}});
    for (const auto& arm : robot_->arms()) {
      if (!arm.hand) continue;
      for (geometry::LinkId link : fingerLinks(*robot_, arm))
        o->fingers[arm.name].emplace_back(link, grown(robot_->link(link).collision, kGripReach));
    }
    object_ = std::move(o);
  }
}

MotionChecker MotionChecker::forPlan(std::shared_ptr<const geometry::RobotModel> robot, const planning::Plan& plan) {
  const std::optional<geometry::Scene> scene =
      plan.scene.empty() ? std::nullopt : std::optional<geometry::Scene>(geometry::readScene(plan.scene));
  return MotionChecker(std::move(robot), scene ? &*scene : nullptr, plan.object ? &*plan.object : nullptr);
}

namespace {

std::string at(double t) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "at t = " << t << " s";
  return s.str();
}

std::string fixed(double value, int precision = 1) {
  std::ostringstream s;
  s.precision(precision);
  s << std::fixed << value;
  return s.str();
}

// A segment of tm seconds from a to b, as the controller checks each group's commanded point
// (checkGroupPoint: sizes, limits, the mean speed), the time added to what it says.
void checkSpeeds(const geometry::RobotModel& robot, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double tm,
                 std::size_t point, double t) {
  try {
    for (const auto& g : robot.groups())
      checkGroupPoint(robot, g, geometry::groupValues(g, a), geometry::groupValues(g, b), tm, point);
  } catch (const ControllerError& e) {
    throw ControllerError(e.code(), std::string(e.what()) + ", " + at(t));
  }
}

// Both hands on the object keep the relative pose of their TCPs the step started with.
void checkChain(const geometry::RobotModel& robot, geometry::KinematicsData& kinematics,
                const MotionChecker::Holding& holding, const Eigen::VectorXd& q, double t) {
  const planning::ChainError e = planning::chainError(
      holding.T_first_second, planning::handsRelativePose(robot, kinematics, q, *holding.first, *holding.second));
  if (e.within()) return;
  throw ControllerError(ControllerError::kLimit,
                        "both hands hold the object but their relative pose strays " + fixed(e.position * 1e3, 3) +
                            " mm, " + fixed(e.angle * 180 / M_PI, 3) + " deg (at most " +
                            fixed(planning::kChainPositionLimit * 1e3, 3) + " mm, " +
                            fixed(planning::kChainAngleLimit * 180 / M_PI, 3) + " deg) " + at(t));
}

}  // namespace

std::size_t MotionChecker::check(const TimedPath& path, double sample_period) const {
  return check(executedPoints(path, sample_period), nullptr);
}

std::size_t MotionChecker::check(const std::vector<std::pair<double, Eigen::VectorXd>>& points) const {
  return check(points, nullptr);
}

std::size_t MotionChecker::check(const std::vector<std::pair<double, Eigen::VectorXd>>& points,
                                 const Holding* holding) const {
  geometry::CollisionData data(*world_);
  geometry::KinematicsData kinematics(robot());
  std::vector<geometry::MovableObject> objects;
  if (holding) objects.push_back(holding->object);
  const bool chain = holding && holding->second;
  std::size_t checks = 0;
  const auto collision = [&](const geometry::CollidingPair& pair, double t) {
    return ControllerError(ControllerError::kCollision, pair.body_a + " collides with " + pair.body_b + " " + at(t));
  };
  double t = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto& [tm, q] = points[k];
    t += tm;
    if (!q.allFinite()) throw ControllerError(ControllerError::kLimit, "a configuration is not finite " + at(t));
    if (auto violation = robot().limitViolation(q, 1e-9))
      throw ControllerError(ControllerError::kLimit, *violation + " " + at(t));
    if (k == 0) {
      ++checks;
      const auto r = geometry::checkCollision(*world_, data, q, objects);
      if (r.collision) throw collision(r.pairs.front(), t);
      if (chain) checkChain(robot(), kinematics, *holding, q, t);
      continue;
    }
    const Eigen::VectorXd& from = points[k - 1].second;
    checkSpeeds(robot(), from, q, tm, k, t);
    const double fastest = geometry::fastestPoint(*world_, from, q, objects);
    if (replay_step) {
      const int samples = std::max(1, static_cast<int>(std::ceil(fastest / *replay_step)));
      for (int s = 1; s <= samples; ++s, ++checks) {
        const double f = static_cast<double>(s) / samples;
        const auto r = geometry::checkCollision(*world_, data, from + f * (q - from), objects);
        if (r.collision) throw collision(r.pairs.front(), t - tm + f * tm);
      }
    } else {
      // Proved free along the whole chord, not sampled (geometry/segment_check.h).
      const geometry::SegmentCheck segment = geometry::checkSegment(*world_, data, from, q, objects);
      checks += static_cast<std::size_t>(segment.configurations);
      if (!segment.free) throw collision(segment.pair, t - tm + segment.at * tm);
    }
    if (!chain) continue;
    const int pieces = std::max(1, static_cast<int>(std::ceil(fastest / kChainStep)));
    for (int s = 1; s <= pieces; ++s) {
      const double f = static_cast<double>(s) / pieces;
      checkChain(robot(), kinematics, *holding, from + f * (q - from), t - tm + f * tm);
    }
  }
  return checks;
}

namespace {

// The links of the hands that may touch the object during a step: the holder's; both hands where
// a hand closes on it or opens off it, and while the hands pass it over (a second hand comes to
// it, or the first backs off it).
std::vector<geometry::LinkId> touchingLinks(const geometry::RobotModel& robot, const planning::PlanStep& step,
                                            const std::optional<std::string>& holder,
                                            const std::optional<std::string>& second) {
  using planning::StepKind;
  const bool both = planning::isHandAction(step.kind) ||
                    (holder && (step.kind == StepKind::kApproach || step.kind == StepKind::kRetreat)) ||
                    second.has_value();
  std::vector<geometry::LinkId> links;
  for (const auto& arm : robot.arms()) {
    if (!arm.hand) continue;
    if (both || (holder && arm.name == *holder)) {
      const auto hand = planning::handModel(robot, arm).links;
      links.insert(links.end(), hand.begin(), hand.end());
    }
  }
  return links;
}

// The hand's opening, as the controller commands it (twice the first finger joint).
double opening(const geometry::RobotModel& robot, const std::string& arm, const Eigen::VectorXd& q) {
  return 2.0 * q[robot.groups()[*robot.armNamed(arm).hand].variables.front()];
}

std::vector<std::string> hands(const planning::ObjectCarry& carry) {
  std::vector<std::string> out;
  if (carry.holder()) out.push_back(*carry.holder());
  if (carry.secondHand()) out.push_back(*carry.secondHand());
  return out;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

// Walks a plan step by step, following the object from the fingers: where it is during each step
// (its Holding), and that each step does to it only what its kind says (see motion_check.h).
class PlanWalk {
 public:
  PlanWalk(const MotionChecker& checker, const planning::Plan& plan) : checker_(checker), plan_(plan) {
    if (checker.object_) carry_.emplace(checker.robot(), checker.object_->initial);
  }

  // The object during step i, for i = 0, 1, ... in turn (none without an object). Throws
  // ControllerError (kDrop) when the step's hands let go of it, or take it, as they must not.
  std::optional<MotionChecker::Holding> next(std::size_t i);

 private:
  MotionChecker::Holding holding(const planning::PlanStep& step);
  void requireClosedOn(const std::string& arm, const Eigen::VectorXd& q);

  const MotionChecker& checker_;
  const planning::Plan& plan_;
  std::optional<planning::ObjectCarry> carry_;
  std::map<std::string, double> grip_;  // each holding hand's opening on the object
};

MotionChecker::Holding PlanWalk::holding(const planning::PlanStep& step) {
  const geometry::RobotModel& robot = checker_.robot();
  const MotionChecker::Object& object = *checker_.object_;
  const geometry::Pose T_world_object = carry_->at(step.path.front());
  MotionChecker::Holding h{{object.model.name, object.geometry, std::nullopt, T_world_object,
                            touchingLinks(robot, step, carry_->holder(), carry_->secondHand()), true,
                            geometry::kContactTolerance}};
  if (!carry_->holder()) return h;
  geometry::KinematicsData kinematics(robot);
  geometry::forwardKinematics(robot, step.path.front(), kinematics);
  h.object.attached_to = robot.armNamed(*carry_->holder()).tcp;
  h.object.pose = kinematics.linkPose(*h.object.attached_to).inverse() * T_world_object;
  if (carry_->secondHand()) {  // a closed chain: the hands keep the relative pose they take the step with
    h.first = &robot.armNamed(*carry_->holder());
    h.second = &robot.armNamed(*carry_->secondHand());
    h.T_first_second = planning::handsRelativePose(robot, kinematics, step.path.front(), *h.first, *h.second);
  }
  return h;
}

void PlanWalk::requireClosedOn(const std::string& arm, const Eigen::VectorXd& q) {
  const geometry::RobotModel& robot = checker_.robot();
  const MotionChecker::Object& object = *checker_.object_;
  geometry::KinematicsData kinematics(robot);
  geometry::forwardKinematics(robot, q, kinematics);
  for (const auto& [link, finger] : object.fingers.at(arm)) {
    if (geometry::collide(finger, kinematics.linkPose(link), object.geometry, carry_->pose())) continue;
    throw ControllerError(ControllerError::kDrop, "the " + arm + " hand closes, but " + robot.link(link).name +
                                                      " stays more than " + fixed(kGripReach * 1e3) +
                                                      " mm off the object: the hand does not hold it");
  }
}

std::optional<MotionChecker::Holding> PlanWalk::next(std::size_t i) {
  if (!carry_) return std::nullopt;
  const geometry::RobotModel& robot = checker_.robot();
  const planning::PlanStep& step = plan_.steps[i];
  const bool release = step.kind == planning::StepKind::kRelease;
  const std::vector<std::string> before = hands(*carry_);
  if (release && step.arm != "both" && !contains(before, step.arm))
    throw ControllerError(ControllerError::kDrop, "the " + step.arm + " hand lets go of an object it does not hold");
  if (release && before.empty())
    throw ControllerError(ControllerError::kDrop, "a release, but no hand holds the object");
  MotionChecker::Holding h = holding(step);
  // The hands on it stay closed, but those this step lets go: a hand that opens drops it.
  for (const std::string& arm : before) {
    if (release && (step.arm == arm || step.arm == "both")) continue;
    for (const auto& q : step.path) {
      const double wider = opening(robot, arm, q) - grip_[arm];
      if (wider <= kGripTolerance) continue;
      throw ControllerError(ControllerError::kDrop,
                            "the " + arm + " hand opens " + fixed(wider * 1e3) +
                                " mm wider than it closed on the object while it holds it: it would drop it (only a "
                                "release step lets go)");
    }
  }
  carry_->at(step.path.back());
  carry_->finish(step);
  for (const std::string& arm : hands(*carry_)) {
    if (contains(before, arm)) continue;
    requireClosedOn(arm, step.path.back());
    grip_[arm] = opening(robot, arm, step.path.back());
  }
  if (release && !carry_->holder()) {
    if (!checker_.checks_cell_)
      throw ControllerError(ControllerError::kDrop,
                            "the object is let go, and the plan names no scene to show what holds it up there");
    const planning::SupportVerdict rest =
        planning::supportAt(checker_.object_->model, carry_->pose(), checker_.supports_, geometry::kContactTolerance);
    if (!rest.supported)
      throw ControllerError(ControllerError::kDrop, "the object is let go " + rest.why + ": it would fall");
  }
  return h;
}

std::size_t MotionChecker::checkInStep(const planning::Plan& plan, std::size_t step, const TimedPath& path,
                                       double sample_period) const {
  PlanWalk walk(*this, plan);
  std::optional<Holding> holding;
  for (std::size_t i = 0; i <= step && i < plan.steps.size(); ++i) holding = walk.next(i);
  return check(executedPoints(path, sample_period), holding ? &*holding : nullptr);
}

std::size_t checkPlan(const MotionChecker& checker, const planning::Plan& plan, const TimingLimits& limits,
                      double sample_period, std::size_t first, std::size_t* failed) {
  return checkPlan(checker, plan, limits, executedSampling(sample_period), first, failed);
}

std::size_t checkPlan(const MotionChecker& checker, const planning::Plan& plan, const TimingLimits& limits,
                      const Sampling& sampling, std::size_t first, std::size_t* failed) {
  const auto refuse = [&](std::size_t i, const ControllerError& e) {
    if (failed) *failed = i;
    return ControllerError(e.code(), "step " + std::to_string(i) + " (" +
                                         std::string(planning::toString(plan.steps[i].kind)) + "): " + e.what());
  };
  // The plan whole first: each step starts where the one before it ended.
  for (std::size_t i = std::max<std::size_t>(first, 1); i < plan.steps.size(); ++i) {
    const double gap = (plan.steps[i].path.front() - plan.steps[i - 1].path.back()).cwiseAbs().maxCoeff();
    if (gap <= kContinuity) continue;
    throw refuse(i, ControllerError(ControllerError::kGap, "starts " + fixed(gap, 4) + " rad from where step " +
                                                               std::to_string(i - 1) + " ended (at most " +
                                                               fixed(kContinuity, 4) + "): the plan has a gap"));
  }
  PlanWalk walk(checker, plan);
  std::size_t checks = 0;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    try {
      const std::optional<MotionChecker::Holding> holding = walk.next(i);
      if (i < first) continue;
      checks += checker.check(sampling(parameterize(plan.steps[i].path, limits)), holding ? &*holding : nullptr);
    } catch (const ControllerError& e) {
      throw refuse(i, e);
    }
  }
  return checks;
}

}  // namespace cellplan::execution
