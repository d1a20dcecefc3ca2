// Speed of time parameterisation (issue 6 target: a 100-waypoint two-arm path under 1 ms), and
// the motion time of a plan at the default limits against the public URDF's placeholder 0.5 rad/s.

#include <benchmark/benchmark.h>

#include <random>

#include "execution/time_parameterization.h"
#include "geometry/robot_loader.h"
#include "test_plans.h"

namespace {

using namespace cellplan;

const std::shared_ptr<const geometry::RobotModel>& robot() {
  static const auto model = geometry::loadRobot(std::string(CELLPLAN_DATASETS_DIR) + "/robots/hironx/hironx.robot.json");
  return model;
}

void BM_TimeParameterisation100WaypointTwoArmPath(benchmark::State& state) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> step(0.0, 0.03);
  std::vector<Eigen::VectorXd> path{robot()->namedPose("initial")};
  while (path.size() < 100) {
    Eigen::VectorXd q = path.back();
    for (const char* arm : {"rarm", "larm"}) {
      for (int v : robot()->groupNamed(arm).variables) q[v] += step(rng);
    }
    path.push_back(q.cwiseMax(robot()->lowerLimits()).cwiseMin(robot()->upperLimits()));
  }
  const execution::TimingLimits limits = execution::timingLimits(*robot());
  double duration = 0.0;
  for (auto _ : state) duration = execution::parameterize(path, limits).duration();
  state.counters["motion_s"] = duration;
}
BENCHMARK(BM_TimeParameterisation100WaypointTwoArmPath)->Unit(benchmark::kMicrosecond);

// The hand-built pick-and-place plan of the tests (until the planner's task plans exist): its
// motion time at the default limits (1.0 rad/s, 1.5 rad/s^2) and at the URDF's 0.5 rad/s.
void BM_PlanMotionTime(benchmark::State& state) {
  const planning::Plan plan = test::rightPickAndPlace(*robot());
  execution::TimingOptions placeholder;
  placeholder.max_velocity = 0.5;
  const auto fast = execution::timingLimits(*robot()), slow = execution::timingLimits(*robot(), placeholder);
  double t_fast = 0.0, t_slow = 0.0;
  for (auto _ : state) {
    t_fast = t_slow = 0.0;
    for (const auto& step : plan.steps) {
      t_fast += execution::parameterize(step.path, fast).duration();
      t_slow += execution::parameterize(step.path, slow).duration();
    }
  }
  state.counters["motion_s_default_limits"] = t_fast;
  state.counters["motion_s_at_0_5_rad_s"] = t_slow;
}
BENCHMARK(BM_PlanMotionTime)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
