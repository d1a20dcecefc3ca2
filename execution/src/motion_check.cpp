#include "execution/motion_check.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "execution/command_check.h"
#include "execution/controller.h"
#include "geometry/errors.h"
#include "geometry/kinematics.h"
#include "planning/closed_chain.h"
#include "planning/hand_model.h"
#include "planning/object_carry.h"
#include "planning/object_model.h"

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
  std::string name;
  geometry::CollisionGeometry geometry;
  geometry::Pose initial;
};

// The object during one step: its collision object (resting in the world, or attached to the
// holding hand's TCP), and where it rests over the plan (T_world_object), near which a held
// object touches its support.
struct MotionChecker::Holding {
  geometry::MovableObject object;
  const std::vector<geometry::Pose>* rests = nullptr;
  // Both hands on it: the arms and the relative pose of their TCPs they keep (a closed chain).
  const geometry::Arm* first = nullptr;
  const geometry::Arm* second = nullptr;
  geometry::Pose T_first_second = geometry::Pose::Identity();
};

MotionChecker::MotionChecker(std::shared_ptr<const geometry::RobotModel> robot, const geometry::Scene* scene,
                             const planning::Plan::Object* object)
    : robot_(std::move(robot)),
      world_(std::make_shared<const geometry::CollisionWorld>(
          robot_, scene ? geometry::environmentOf(*scene) : std::vector<geometry::EnvironmentObject>{})),
      checks_cell_(scene != nullptr) {
  if (object) {
    planning::ObjectOptions options;
    options.scale = object->scale;
    const planning::ObjectModel model = planning::loadObject(object->mesh, options);
    object_ = std::make_shared<const Object>(Object{model.name, planning::collisionGeometry(model), object->initial});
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

// A segment of tm seconds from a to b, as the controller checks each group's commanded point
// (checkGroupPoint: sizes, limits, the mean speed), the time added to what it says.
void checkSegment(const geometry::RobotModel& robot, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double tm,
                  std::size_t point, double t) {
  try {
    for (const auto& g : robot.groups())
      checkGroupPoint(robot, g, geometry::groupValues(g, a), geometry::groupValues(g, b), tm, point);
  } catch (const ControllerError& e) {
    throw ControllerError(e.code(), std::string(e.what()) + ", " + at(t));
  }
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
  std::size_t checks = 0;
  const auto collisionFree = [&](const Eigen::VectorXd& q, double t) {
    ++checks;
    if (holding && holding->object.attached_to) {
      // Held: against the cell too, but where it is lifted off or lowered onto its support.
      geometry::forwardKinematics(robot(), q, kinematics);
      const geometry::Pose T_world_object = kinematics.linkPose(*holding->object.attached_to) * holding->object.pose;
      objects.front().check_environment = true;
      for (const auto& rest : *holding->rests)
        if ((rest.translation() - T_world_object.translation()).norm() <= support_contact)
          objects.front().check_environment = false;
    }
    if (holding && holding->second) {
      const planning::ChainError e =
          planning::chainError(holding->T_first_second,
                               planning::handsRelativePose(robot(), kinematics, q, *holding->first, *holding->second));
      if (!e.within()) {
        std::ostringstream what;
        what.precision(3);
        what << std::fixed << "both hands hold the object but their relative pose strays " << e.position * 1e3
             << " mm, " << e.angle * 180 / M_PI << " deg (at most " << planning::kChainPositionLimit * 1e3 << " mm, "
             << planning::kChainAngleLimit * 180 / M_PI << " deg) " << at(t);
        throw ControllerError(ControllerError::kLimit, what.str());
      }
    }
    const auto r = geometry::checkCollision(*world_, data, q, objects);
    if (r.collision) {
      throw ControllerError(ControllerError::kCollision,
                            r.pairs.front().body_a + " collides with " + r.pairs.front().body_b + " " + at(t));
    }
  };
  double t = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto& [tm, q] = points[k];
    t += tm;
    if (!q.allFinite()) throw ControllerError(ControllerError::kLimit, "a configuration is not finite " + at(t));
    if (auto violation = robot().limitViolation(q, 1e-9))
      throw ControllerError(ControllerError::kLimit, *violation + " " + at(t));
    if (k == 0) {
      collisionFree(q, t);
      continue;
    }
    const Eigen::VectorXd& from = points[k - 1].second;
    checkSegment(robot(), from, q, tm, k, t);
    const int pieces = std::max(1, static_cast<int>(std::ceil((q - from).cwiseAbs().maxCoeff() / resolution)));
    for (int s = 1; s <= pieces; ++s) {
      const double f = static_cast<double>(s) / pieces;
      collisionFree(from + f * (q - from), t - tm + f * tm);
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

}  // namespace

std::size_t checkPlan(const MotionChecker& checker, const planning::Plan& plan, const TimingLimits& limits,
                      double sample_period, std::size_t first, std::size_t* failed) {
  return checkPlan(checker, plan, limits, executedSampling(sample_period), first, failed);
}

std::size_t checkPlan(const MotionChecker& checker, const planning::Plan& plan, const TimingLimits& limits,
                      const Sampling& sampling, std::size_t first, std::size_t* failed) {
  const geometry::RobotModel& robot = checker.robot();
  const MotionChecker::Object* object = checker.object_.get();
  // Where the object rests over the plan: where it starts and wherever a hand leaves it.
  std::vector<geometry::Pose> rests;
  if (object) {
    planning::ObjectCarry carry(robot, object->initial);
    rests.push_back(object->initial);
    for (const auto& step : plan.steps) {
      carry.at(step.path.back());
      const bool held = carry.holder().has_value();
      carry.finish(step);
      if (held && !carry.holder()) rests.push_back(carry.pose());
    }
  }
  std::optional<planning::ObjectCarry> carry;
  if (object) carry.emplace(robot, object->initial);
  std::size_t checks = 0;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const auto& step = plan.steps[i];
    std::optional<MotionChecker::Holding> holding;
    if (carry) {
      const geometry::Pose T_world_object = carry->at(step.path.front());
      geometry::MovableObject m{object->name,
                                object->geometry,
                                std::nullopt,
                                T_world_object,
                                touchingLinks(robot, step, carry->holder(), carry->secondHand()),
                                false};
      holding = MotionChecker::Holding{std::move(m), &rests};
      if (carry->holder()) {
        geometry::KinematicsData kinematics(robot);
        geometry::forwardKinematics(robot, step.path.front(), kinematics);
        holding->object.attached_to = robot.armNamed(*carry->holder()).tcp;
        holding->object.pose = kinematics.linkPose(*holding->object.attached_to).inverse() * T_world_object;
        if (carry->secondHand()) {  // a closed chain: the hands keep the relative pose they take the step with
          holding->first = &robot.armNamed(*carry->holder());
          holding->second = &robot.armNamed(*carry->secondHand());
          holding->T_first_second =
              planning::handsRelativePose(robot, kinematics, step.path.front(), *holding->first, *holding->second);
        }
      }
      carry->at(step.path.back());
      carry->finish(step);
    }
    if (i < first) continue;
    try {
      checks += checker.check(sampling(parameterize(step.path, limits)), holding ? &*holding : nullptr);
    } catch (const ControllerError& e) {
      if (failed) *failed = i;
      throw ControllerError(
          e.code(), "step " + std::to_string(i) + " (" + std::string(planning::toString(step.kind)) + "): " + e.what());
    }
  }
  return checks;
}

}  // namespace cellplan::execution
