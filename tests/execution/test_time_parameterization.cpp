#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "execution/motion_check.h"
#include "execution/time_parameterization.h"
#include "execution/timed_plan.h"
#include "geometry/errors.h"
#include "test_plans.h"
#include "test_support.h"

namespace cellplan::execution {
namespace {

TimingLimits uniform(int n, double v, double a) {
  return {Eigen::VectorXd::Constant(n, v), Eigen::VectorXd::Constant(n, a)};
}

// Sampled densely, the trajectory stays within the limits (the stretch rule checks 9 points per
// segment; between them a quintic can exceed by a hair: 0.5% allowed).
void expectWithinLimits(const TimedPath& path, const TimingLimits& limits) {
  Eigen::VectorXd q, qd, qdd;
  for (double t = 0.0; t <= path.duration(); t += path.duration() / 2000) {
    path.evaluate(t, q, &qd, &qdd);
    for (Eigen::Index j = 0; j < q.size(); ++j) {
      ASSERT_LE(std::abs(qd[j]), limits.velocity[j] * 1.005) << "joint " << j << " at t " << t;
      ASSERT_LE(std::abs(qdd[j]), limits.acceleration[j] * 1.005) << "joint " << j << " at t " << t;
    }
  }
}

TEST(TimeParameterization, RestToRestIsTheMinimumJerkProfileAtTheBindingLimit) {
  // Hoff-Arbib: peak velocity 1.875 d / T, peak acceleration 5.7735 d / T^2.
  const double d = 1.0;
  const TimedPath velocity_bound =
      parameterize({Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, d)}, uniform(1, 1.0, 100.0));
  EXPECT_GE(velocity_bound.duration(), 1.875 * d / 1.0);
  EXPECT_LE(velocity_bound.duration(), 1.875 * d / 1.0 * 1.03);
  const TimedPath acceleration_bound =
      parameterize({Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, d)}, uniform(1, 100.0, 1.5));
  EXPECT_GE(acceleration_bound.duration(), std::sqrt(5.7735 * d / 1.5) * 0.999);
  EXPECT_LE(acceleration_bound.duration(), std::sqrt(5.7735 * d / 1.5) * 1.03);
  Eigen::VectorXd q, qd, qdd;
  velocity_bound.evaluate(0.5 * velocity_bound.duration(), q, &qd, &qdd);
  EXPECT_NEAR(q[0], 0.5, 1e-12);  // symmetric
  EXPECT_NEAR(qdd[0], 0.0, 1e-9);
}

TEST(TimeParameterization, HundredWaypointPathPassesEveryWaypointWithinLimitsAtRestAtBothEnds) {
  const auto& robot = *test::hironx();
  const TimingLimits limits = timingLimits(robot);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> step(0.0, 0.03);
  std::vector<Eigen::VectorXd> path{robot.namedPose("initial")};
  while (path.size() < 100) {
    Eigen::VectorXd q = path.back();
    for (int v : robot.groupNamed("rarm").variables) q[v] += step(rng);
    for (int v : robot.groupNamed("larm").variables) q[v] += step(rng);
    path.push_back(q.cwiseMax(robot.lowerLimits()).cwiseMin(robot.upperLimits()));
  }
  const TimedPath timed = parameterize(path, limits);
  expectWithinLimits(timed, limits);
  Eigen::VectorXd q, qd, qdd;
  for (std::size_t i = 0; i < path.size(); ++i) {
    timed.evaluate(timed.waypointTimes()[i], q);
    EXPECT_LT((q - path[i]).cwiseAbs().maxCoeff(), 1e-12) << i;
  }
  for (double t : {0.0, timed.duration()}) {
    timed.evaluate(t, q, &qd, &qdd);
    EXPECT_LT(qd.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(qdd.cwiseAbs().maxCoeff(), 1e-9);
  }
}

// The points sent to a controller pass through every waypoint: the controller moves in straight
// lines between them, so a pair of 50 ms samples on either side of a waypoint would cut its
// corner, off the segments the planner checked for collision.
TEST(ExecutedPoints, EveryWaypointIsSentSoNoSegmentCutsACorner) {
  std::vector<Eigen::VectorXd> path;
  for (int k = 0; k < 7; ++k) path.push_back(Eigen::Vector2d(0.1 * k, k % 2 ? 0.3 : 0.0));  // a zigzag
  const TimedPath timed = parameterize(path, uniform(2, 1.0, 2.0));
  const auto points = executedPoints(timed, 0.05);
  double t = 0.0;
  std::size_t next = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& [dt, q] = points[i];
    if (i > 0) {
      EXPECT_GT(dt, 0.0) << "a segment of no duration, which a controller refuses";
    }
    t += dt;
    if (next < path.size() && (q - path[next]).norm() < 1e-9) ++next;
  }
  EXPECT_EQ(next, path.size()) << "waypoint " << next << " was not among the points sent";
  EXPECT_NEAR(t, timed.duration(), 1e-9);
}

TEST(TimeParameterization, DefaultLimitsAreTheConservativeOnesAndScaleWithTheSafetyFactor) {
  const auto& robot = *test::hironx();
  const TimingLimits limits = timingLimits(robot);
  const int j0 = robot.groupNamed("rarm").variables.front();
  EXPECT_EQ(limits.velocity[j0], 1.0);  // real 3.002 rad/s, capped at the conservative 1.0
  EXPECT_EQ(limits.acceleration[j0], 1.5);
  const int finger = robot.groupNamed("rhand").variables.front();
  EXPECT_EQ(limits.velocity[finger], 0.1);  // m/s, the URDF's
  // The factor scales the cap that decides, not the real limit behind it (0.2 x 3.002 would
  // still be over the 1.0 cap), and the accelerations by its square.
  TimingOptions slow;
  slow.safety_factor = 0.2;
  const TimingLimits slowed = timingLimits(robot, slow);
  EXPECT_NEAR(slowed.velocity[j0], 0.2 * 1.0, 1e-12);
  EXPECT_NEAR(slowed.acceleration[j0], 0.04 * 1.5, 1e-12);
  EXPECT_NEAR(slowed.velocity[finger], 0.2 * 0.1, 1e-12);
  EXPECT_NEAR(slowed.acceleration[finger], 0.04 * 0.5, 1e-12);
  TimingOptions uncapped;
  uncapped.max_velocity = 10.0, uncapped.safety_factor = 0.5;
  EXPECT_NEAR(timingLimits(robot, uncapped).velocity[j0], 0.5 * 3.002, 1e-12);  // the real limit decides
}

// Long swings of both arms' first joints, 1.4 rad out and back: long enough that the joints
// reach their 1.0 rad/s caps (a rest-to-rest quintic over d at peak v needs 1.64 v^2 / d of
// acceleration: 1.17 rad/s^2 here, under the 1.5 cap).
planning::Plan capLimitedPlan(const geometry::RobotModel& robot) {
  const Eigen::VectorXd start = robot.namedPose("initial");
  Eigen::VectorXd out = start;
  out[robot.groupNamed("rarm").variables[0]] += 1.4;
  out[robot.groupNamed("larm").variables[0]] -= 1.4;
  planning::Plan plan;
  plan.steps = {{planning::StepKind::kTransit, "both", std::nullopt, std::nullopt, {start, out}},
                {planning::StepKind::kTransit, "both", std::nullopt, std::nullopt, {out, start}}};
  return plan;
}

double motionTime(const planning::Plan& plan, const TimingLimits& limits) {
  double total = 0.0;
  for (const auto& step : plan.steps) total += parameterize(step.path, limits).duration();
  return total;
}

// The highest speed over the plan as a fraction of each joint's limit (sampled every ms).
double peakOverLimit(const planning::Plan& plan, const TimingLimits& limits) {
  double peak = 0.0;
  Eigen::VectorXd q, qd;
  for (const auto& step : plan.steps) {
    const TimedPath timed = parameterize(step.path, limits);
    for (double t = 0.0; t <= timed.duration(); t += 0.001) {
      timed.evaluate(t, q, &qd);
      peak = std::max(peak, qd.cwiseQuotient(limits.velocity).cwiseAbs().maxCoeff());
    }
  }
  return peak;
}

// --safety-factor f stretches the motion by 1/f and keeps every joint within f x its cap, as
// the controller is sent it and between, on a plan bound by the velocity caps and on one bound
// by the acceleration caps (the hand-built pick and place: short moves).
TEST(TimeParameterization, SafetyFactorScalesEveryCapSoMotionTimeStretchesByItsInverse) {
  const auto& robot = *test::hironx();
  const TimingLimits full = timingLimits(robot);
  const planning::Plan capped = capLimitedPlan(robot), short_moves = test::rightPickAndPlace(robot);
  ASSERT_GT(peakOverLimit(capped, full), 0.99);      // at the 1.0 rad/s cap
  ASSERT_LT(peakOverLimit(short_moves, full), 0.9);  // the acceleration decides
  for (const planning::Plan* plan : {&capped, &short_moves}) {
    for (const double f : {0.5, 0.3}) {
      TimingOptions options;
      options.safety_factor = f;
      const TimingLimits slow = timingLimits(robot, options);
      // 0.5 is a power of two: every limit, duration and ratio the stretch rule compares is
      // scaled exactly, so the times double to the last bit (1e-9 allowed). 0.3 is rounded: a
      // comparison at a limit's edge may flip and leave one segment a 1% stretch apart (2%).
      const double ratio = motionTime(*plan, slow) / motionTime(*plan, full);
      if (f == 0.5) {
        EXPECT_NEAR(ratio, 2.0, 1e-9);
      } else {
        EXPECT_NEAR(ratio, 1.0 / f, 0.02 / f);
      }
      EXPECT_LE(peakOverLimit(*plan, slow), 1.005);  // f x the caps (the stretch rule's 0.5%)
      for (const auto& step : plan->steps) {
        const TimedPath timed = parameterize(step.path, slow);
        expectWithinLimits(timed, slow);
        const auto sent = executedPoints(timed, 0.05);
        for (std::size_t k = 1; k < sent.size(); ++k) {
          const Eigen::VectorXd speed = (sent[k].second - sent[k - 1].second).cwiseAbs() / sent[k].first;
          for (Eigen::Index j = 0; j < speed.size(); ++j) ASSERT_LE(speed[j], f * full.velocity[j] * (1 + 1e-9)) << j;
        }
      }
    }
  }
}

TEST(TimeParameterization, TwoArmStepMovesBothArmsOnOneTimeLine) {
  const auto& robot = *test::hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  Eigen::VectorXd a = robot.namedPose("initial"), b = a;
  for (int v : robot.groupNamed("rarm").variables) b[v] += 0.3;
  for (int v : robot.groupNamed("larm").variables) b[v] -= 0.1;
  const TimedPath timed = parameterize({a, b}, timingLimits(robot));
  Eigen::VectorXd q;
  timed.evaluate(0.5 * timed.duration(), q);
  // Half way in time both arms are half way: the same profile scaled per joint.
  for (int v : robot.groupNamed("larm").variables) EXPECT_NEAR(q[v], a[v] - 0.05, 1e-12);
  for (int v : robot.groupNamed("rarm").variables) EXPECT_NEAR(q[v], a[v] + 0.15, 1e-12);
  EXPECT_FALSE(plan.steps.empty());
}

TEST(TimeParameterization, LimitsThatAreNotFinitePositiveNumbersAreRefusedNotIgnored) {
  const auto& robot = *test::hironx();
  for (double bad : {std::nan(""), 0.0, -1.0, std::numeric_limits<double>::infinity()}) {
    TimingOptions options;
    options.max_velocity = bad;
    EXPECT_THROW(timingLimits(robot, options), geometry::InputError) << bad;
    options = {};
    options.safety_factor = bad;
    EXPECT_THROW(timingLimits(robot, options), geometry::InputError) << bad;
  }
  TimingOptions over;
  over.safety_factor = 1.5;  // above the robot's own limits
  EXPECT_THROW(timingLimits(robot, over), geometry::InputError);
}

// A plan's steps one after the other; the samples a plot is drawn through hold every waypoint
// and the fastest moment of every segment, however coarse the period.
TEST(TimedPlan, StepsFollowOneAnotherAndCurveSamplesMissNoVelocityPeak) {
  const auto& robot = *test::hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  const TimingLimits limits = timingLimits(robot);
  const TimedPlan timed = timePlan(plan, limits);
  ASSERT_EQ(timed.steps.size(), plan.steps.size());
  double start = 0.0;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    EXPECT_DOUBLE_EQ(timed.steps[i].start, start) << "step " << i;
    EXPECT_DOUBLE_EQ(timed.steps[i].path.duration(), parameterize(plan.steps[i].path, limits).duration())
        << "step " << i;
    start += timed.steps[i].path.duration();
  }
  EXPECT_DOUBLE_EQ(timed.duration(), start);

  const double period = 1.0;  // coarser than most segments: the waypoints and middles carry the curve
  const std::vector<PlanSample> samples = timed.curveSamples(period);
  Eigen::VectorXd sampled_peak = Eigen::VectorXd::Zero(robot.variableCount());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (k > 0) {
      ASSERT_GE(samples[k].t, samples[k - 1].t) << "in time order";
    }
    sampled_peak = sampled_peak.cwiseMax(samples[k].qd.cwiseAbs());
  }
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const TimedPath& path = timed.steps[i].path;
    for (std::size_t w = 0; w < path.waypoints().size(); ++w) {
      const double t = timed.steps[i].start + path.waypointTimes()[w];
      const bool held = std::any_of(samples.begin(), samples.end(), [&](const PlanSample& s) {
        return s.step == i && std::abs(s.t - t) < 1e-12 && (s.q - path.waypoints()[w]).norm() < 1e-12;
      });
      EXPECT_TRUE(held) << "step " << i << " waypoint " << w;
    }
  }
  // Against a dense sampling (1 ms): a stop-at-each segment is fastest at its middle, so the
  // curve samples reach at least as high (and, the dense one being near the top, hardly higher:
  // 0.1 %, a 1 ms step's distance from the peak on a 0.1 s segment).
  Eigen::VectorXd q, qd, dense_peak = Eigen::VectorXd::Zero(robot.variableCount());
  for (const auto& step : timed.steps)
    for (double t = 0.0; t <= step.path.duration(); t += 1e-3)
      step.path.evaluate(t, q, &qd), dense_peak = dense_peak.cwiseMax(qd.cwiseAbs());
  for (int v = 0; v < robot.variableCount(); ++v) {
    EXPECT_GE(sampled_peak[v], dense_peak[v] - 1e-12) << robot.variableName(v);
    EXPECT_LE(sampled_peak[v], dense_peak[v] * 1.001 + 1e-12) << robot.variableName(v);
  }
  EXPECT_GT(dense_peak.maxCoeff(), 0.1) << "the plan moves";
  EXPECT_THROW(timed.curveSamples(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace cellplan::execution
