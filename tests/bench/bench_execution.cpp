// Speed of time parameterisation (issue 6 target: a 100-waypoint two-arm path under 1 ms), and
// the motion time of a plan at the default limits against the public URDF's placeholder 0.5 rad/s.

#include <benchmark/benchmark.h>

#include <random>

#include "execution/time_parameterization.h"
#include "geometry/robot_loader.h"
#include "execution/simulator_client.h"
#include "sim_process.h"
#include "test_plans.h"

#include <algorithm>
#include <chrono>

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

// A request and its answer through hironx-sim on loopback: reading the joint state, and a small
// motion command (validated, queued). Median and 90th percentile over 1,000 each.
void BM_SimulatorCommandRoundTrip(benchmark::State& state) {
  test::SimProcess sim({"--time-scale", "1000"});
  execution::SimulatorClient client(*robot(), sim.address());
  Eigen::VectorXd angles = geometry::groupValues(robot()->groupNamed("rarm"), client.jointAngles());
  std::vector<double> read_us, move_us;
  for (auto _ : state) {
    read_us.clear(), move_us.clear();
    for (int k = 0; k < 1000; ++k) {
      auto t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(client.jointAngles());
      auto t1 = std::chrono::steady_clock::now();
      angles[5] += (k % 2 ? -1 : 1) * 1e-3;
      client.setJointAnglesOfGroup("rarm", angles, 0.01);
      auto t2 = std::chrono::steady_clock::now();
      read_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      move_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
    }
  }
  std::sort(read_us.begin(), read_us.end());
  std::sort(move_us.begin(), move_us.end());
  state.counters["read_median_us"] = read_us[500];
  state.counters["read_p90_us"] = read_us[900];
  state.counters["command_median_us"] = move_us[500];
  state.counters["command_p90_us"] = move_us[900];
}
BENCHMARK(BM_SimulatorCommandRoundTrip)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
