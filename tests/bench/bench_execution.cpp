// Speed of time parameterisation (issue 6 target: a 100-waypoint two-arm path under 1 ms), and
// the motion time of a plan at the default limits against the public URDF's placeholder 0.5 rad/s.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <random>
#include <thread>

#include "execution/simulator_client.h"
#include "execution/time_parameterization.h"
#include "geometry/robot_loader.h"
#include "sim_process.h"
#include "sim_socket.h"
#include "test_paths.h"
#include "test_plans.h"

namespace {

using namespace cellplan;

const std::shared_ptr<const geometry::RobotModel>& robot() {
  static const auto model = geometry::loadRobot(test::datasetsDir() / "robots/hironx/hironx.robot.json");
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

// emergencyStop under hostile load (issue 13's target: p99 under 100 ms): 8 idle connections and
// subscribers that never read (a new one each second: the simulator drops each), while a motion
// runs; 200 stops, each from request sent to answer received, and to the stop in the simulator's
// own record (--record, ms resolution).
void BM_EmergencyStopUnderHostileClients(benchmark::State& state) {
  const std::string record = (std::filesystem::temp_directory_path() / "cellplan_bench_stops.jsonl").string();
  std::filesystem::remove(record);
  test::SimProcess sim({"--record", record});
  std::vector<std::unique_ptr<test::RawSocket>> idle;
  for (int i = 0; i < 8; ++i) idle.push_back(std::make_unique<test::RawSocket>(sim.port()));
  test::NeverReadingSubscribers never_read(sim.port());
  test::RawSocket ctl(sim.port()), stopper(sim.port());
  std::vector<double> answer_ms, recorded_ms;
  for (auto _ : state) {
    answer_ms.clear(), recorded_ms.clear();
    for (int k = 0; k < 200; ++k) {
      never_read.keep();
      ctl.call("servoOn");
      const auto arm = test::movedFromDefault(*robot(), "rarm", k % 2 ? 0.0 : 0.2);
      ctl.call("setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", arm}, {"tm", 2.0}});
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      const auto sent_ms = test::wallMs();
      const auto t0 = std::chrono::steady_clock::now();
      if (!stopper.call("emergencyStop", nlohmann::json::object(), 1.0).contains("result")) {
        state.SkipWithError("an emergency stop went unanswered");
        return;
      }
      answer_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      const auto stops = test::readStops(record);
      if (!stops.empty()) recorded_ms.push_back(static_cast<double>(stops.back().value("wall_ms", sent_ms) - sent_ms));
    }
  }
  for (auto* v : {&answer_ms, &recorded_ms}) std::sort(v->begin(), v->end());
  auto at = [](const std::vector<double>& v, double p) {
    return v.empty() ? -1.0 : v[static_cast<std::size_t>(p * (v.size() - 1))];
  };
  state.counters["answer_median_ms"] = at(answer_ms, 0.5);
  state.counters["answer_p99_ms"] = at(answer_ms, 0.99);
  state.counters["answer_max_ms"] = at(answer_ms, 1.0);
  state.counters["recorded_median_ms"] = at(recorded_ms, 0.5);
  state.counters["recorded_p99_ms"] = at(recorded_ms, 0.99);
  state.counters["recorded_max_ms"] = at(recorded_ms, 1.0);
  state.counters["stops"] = static_cast<double>(answer_ms.size());
  std::filesystem::remove(record);
}
BENCHMARK(BM_EmergencyStopUnderHostileClients)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
