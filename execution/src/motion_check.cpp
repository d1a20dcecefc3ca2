#include "execution/motion_check.h"

#include <cmath>
#include <sstream>

#include "execution/controller.h"
#include "geometry/errors.h"

namespace cellplan::execution {

std::vector<std::pair<double, Eigen::VectorXd>> executedPoints(const TimedPath& path, double sample_period) {
  const auto samples = path.sample(sample_period);
  std::vector<std::pair<double, Eigen::VectorXd>> points;
  if (samples.empty()) return points;
  points.emplace_back(0.0, samples.front().second);
  for (std::size_t k = 1; k < samples.size(); ++k) {
    const double tm = samples[k].first - samples[k - 1].first;
    if (tm > 0.0) points.emplace_back(tm, samples[k].second);
  }
  return points;
}

MotionChecker::MotionChecker(std::shared_ptr<const geometry::RobotModel> robot, const geometry::Scene* scene)
    : robot_(std::move(robot)),
      world_(std::make_shared<const geometry::CollisionWorld>(
          robot_, scene ? geometry::environmentOf(*scene) : std::vector<geometry::EnvironmentObject>{})),
      checks_cell_(scene != nullptr) {}

MotionChecker MotionChecker::forPlan(std::shared_ptr<const geometry::RobotModel> robot, const planning::Plan& plan) {
  if (plan.scene.empty()) return MotionChecker(std::move(robot), nullptr);
  const geometry::Scene scene = geometry::readScene(plan.scene);
  return MotionChecker(std::move(robot), &scene);
}

namespace {

std::string at(double t) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "at t = " << t << " s";
  return s.str();
}

// The mean speed over a segment of tm seconds, as a controller checks a commanded point.
void checkSegmentSpeed(const geometry::RobotModel& robot, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double tm,
                       double t) {
  for (int v = 0; v < robot.variableCount(); ++v) {
    const double speed = std::abs(b[v] - a[v]) / tm;
    if (speed > robot.velocityLimits()[v] * (1 + 1e-6)) {
      std::ostringstream why;
      why << robot.variableName(v) << " at " << speed << " rad/s over its limit " << robot.velocityLimits()[v] << " "
          << at(t);
      throw ControllerError(ControllerError::kLimit, why.str());
    }
  }
}

}  // namespace

std::size_t MotionChecker::check(const TimedPath& path, double sample_period) const {
  const auto points = executedPoints(path, sample_period);
  geometry::CollisionData data(*world_);
  std::size_t checks = 0;
  const auto collisionFree = [&](const Eigen::VectorXd& q, double t) {
    ++checks;
    const auto r = geometry::checkCollision(*world_, data, q);
    if (r.collision) {
      throw ControllerError(ControllerError::kCollision, r.pairs.front().body_a + " collides with " +
                                                             r.pairs.front().body_b + " " + at(t));
    }
  };
  double t = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto& [tm, q] = points[k];
    t += tm;
    if (!q.allFinite()) throw ControllerError(ControllerError::kLimit, "a configuration is not finite " + at(t));
    if (auto violation = robot().limitViolation(q, 1e-9)) throw ControllerError(ControllerError::kLimit, *violation + " " + at(t));
    if (k == 0) {
      collisionFree(q, t);
      continue;
    }
    const Eigen::VectorXd& from = points[k - 1].second;
    checkSegmentSpeed(robot(), from, q, tm, t);
    const int pieces = std::max(1, static_cast<int>(std::ceil((q - from).cwiseAbs().maxCoeff() / resolution)));
    for (int s = 1; s <= pieces; ++s) {
      const double f = static_cast<double>(s) / pieces;
      collisionFree(from + f * (q - from), t - tm + f * tm);
    }
  }
  return checks;
}

std::size_t checkPlan(const MotionChecker& checker, const planning::Plan& plan, const TimingLimits& limits,
                      double sample_period, std::size_t first, std::size_t* failed) {
  std::size_t checks = 0;
  for (std::size_t i = first; i < plan.steps.size(); ++i) {
    const auto& step = plan.steps[i];
    try {
      checks += checker.check(parameterize(step.path, limits), sample_period);
    } catch (const ControllerError& e) {
      if (failed) *failed = i;
      throw ControllerError(e.code(), "step " + std::to_string(i) + " (" + std::string(planning::toString(step.kind)) +
                                          "): " + e.what());
    }
  }
  return checks;
}

}  // namespace cellplan::execution
