// Speed of the robot model's hot paths: FK per arm, IK per pose, full-robot collision checks in
// a table-top cell. Run with scripts/bench.sh (pinned to one core). Targets (issue 2): FK under
// 2 us per arm, IK median under 50 us, at least 50,000 collision checks per second.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>

#include "geometry/arm_ik.h"
#include "geometry/collision_world.h"
#include "geometry/kinematics.h"
#include "geometry/robot_loader.h"
#include "planning/reachability.h"
#include "test_paths.h"

namespace {

using namespace cellplan::geometry;

const std::shared_ptr<const RobotModel>& robot() {
  static const auto model = loadRobot(cellplan::test::datasetsDir() / "robots/hironx/hironx.robot.json");
  return model;
}

std::vector<Eigen::VectorXd> randomConfigurations(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < count; ++i) qs.push_back(robot()->randomConfiguration(rng));
  return qs;
}

void BM_ForwardKinematicsArm(benchmark::State& state) {
  const auto qs = randomConfigurations(1024, 1);
  const Arm& arm = robot()->armNamed("right");
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(tcpPose(*robot(), arm, qs[i++ & 1023]));
}
BENCHMARK(BM_ForwardKinematicsArm);

void BM_ForwardKinematicsAllLinks(benchmark::State& state) {
  const auto qs = randomConfigurations(1024, 2);
  KinematicsData data(*robot());
  std::size_t i = 0;
  for (auto _ : state) {
    forwardKinematics(*robot(), qs[i++ & 1023], data);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ForwardKinematicsAllLinks);

struct IkCase {
  Pose target;
  Eigen::VectorXd seed;
};

std::vector<IkCase> reachablePoses(const ArmIkSolver& solver, int count) {
  std::vector<IkCase> cases;
  for (const auto& q : randomConfigurations(count, 3)) cases.push_back({tcpPose(*robot(), solver.arm(), q), q});
  return cases;
}

// Mean time per pose over 1,000 reachable poses (FK of random configurations), all solutions each.
void BM_InverseKinematics(benchmark::State& state) {
  const ArmIkSolver solver(*robot(), "right");
  const auto cases = reachablePoses(solver, 1000);
  std::size_t i = 0;
  for (auto _ : state) {
    const IkCase& c = cases[i++ % cases.size()];
    benchmark::DoNotOptimize(solver.solve(c.target, {c.seed}));
  }
}
BENCHMARK(BM_InverseKinematics);

// The median and 90th percentile over the same 1,000 poses, timed one by one.
void BM_InverseKinematicsMedianOverPoses(benchmark::State& state) {
  const ArmIkSolver solver(*robot(), "right");
  const auto cases = reachablePoses(solver, 1000);
  std::vector<double> us;
  for (auto _ : state) {
    us.clear();
    for (const auto& c : cases) {
      const auto start = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(solver.solve(c.target, {c.seed}));
      us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
    }
  }
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p90_us"] = us[us.size() * 9 / 10];
  state.counters["max_us"] = us.back();
}
BENCHMARK(BM_InverseKinematicsMedianOverPoses)->Unit(benchmark::kMillisecond)->Iterations(5);

// Self-collision plus the robot against a table-top cell (table and a few objects on it).
CollisionWorld tableTopCell() {
  cellplan::planning::TableTop table;
  std::vector<EnvironmentObject> cell{cellplan::planning::tableObject(table)};
  const double boxes[][3] = {{0.30, -0.20, 0.05}, {0.35, 0.15, 0.08}, {0.45, 0.0, 0.12}};
  int n = 0;
  for (const auto& b : boxes) {
    Pose T = Pose::Identity();
    T.translation() = Eigen::Vector3d(b[0], b[1], table.height + b[2] / 2);
    cell.push_back({"object" + std::to_string(n++), {{Box{Eigen::Vector3d(0.06, 0.06, b[2])}, T}}});
  }
  return CollisionWorld(robot(), cell);
}

void collisionChecks(benchmark::State& state, const std::vector<Eigen::VectorXd>& qs) {
  const CollisionWorld world = tableTopCell();
  CollisionData data(world);
  std::size_t i = 0, hits = 0;
  for (auto _ : state) hits += checkCollision(world, data, qs[i++ % qs.size()]).collision;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["in_collision"] = double(hits) / double(state.iterations());
}

void BM_FullRobotCollisionCheckInitialPose(benchmark::State& state) {
  collisionChecks(state, {robot()->namedPose("initial")});
}
BENCHMARK(BM_FullRobotCollisionCheckInitialPose);

// Random configurations: many collide, and the check stops at the first colliding pair.
void BM_FullRobotCollisionCheckRandom(benchmark::State& state) {
  collisionChecks(state, randomConfigurations(1024, 4));
}
BENCHMARK(BM_FullRobotCollisionCheckRandom);

// Collision-free configurations near the table: every pair must be checked.
void BM_FullRobotCollisionCheckFreeNearTable(benchmark::State& state) {
  const CollisionWorld world = tableTopCell();
  CollisionData data(world);
  std::vector<Eigen::VectorXd> free;
  const Eigen::VectorXd initial = robot()->namedPose("initial");
  std::mt19937_64 rng(5);
  std::normal_distribution<double> jitter(0.0, 0.3);
  while (free.size() < 256) {
    Eigen::VectorXd q = initial;
    for (int v = 3; v < 15; ++v) q[v] += jitter(rng);
    q = q.cwiseMax(robot()->lowerLimits()).cwiseMin(robot()->upperLimits());
    if (!checkCollision(world, data, q).collision) free.push_back(q);
  }
  collisionChecks(state, free);
}
BENCHMARK(BM_FullRobotCollisionCheckFreeNearTable);

}  // namespace

BENCHMARK_MAIN();
