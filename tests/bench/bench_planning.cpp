// Speed of the grasp and placement planners (issue 4 targets: grasps of a 1,000-triangle object
// under 50 ms, placements on the default scene's surfaces under 20 ms), and how many
// (grasp, placement, arm) triples the robot reaches. Run with scripts/bench.sh.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "execution/motion_check.h"
#include "execution/time_parameterization.h"
#include "geometry/arm_ik.h"
#include "geometry/robot_loader.h"
#include "geometry/scene.h"
#include "geometry/segment_check.h"
#include "planning/grasp_planner.h"
#include "planning/grasp_reachability.h"
#include "planning/motion_planner.h"
#include "planning/placement_planner.h"
#include "planning/reachability.h"
#include "planning/task_planner.h"
#include "test_meshes.h"
#include "test_paths.h"

namespace {

using namespace cellplan;

const std::string kDatasets = cellplan::test::datasetsDir().string();

const std::shared_ptr<const geometry::RobotModel>& robot() {
  static const auto model = geometry::loadRobot(kDatasets + "/robots/hironx/hironx.robot.json");
  return model;
}

void BM_GraspsOf1000TriangleCylinder(benchmark::State& state) {
  const planning::ObjectModel can = planning::makeObject("can", test::cylinderMesh(0.03, 0.08, 250));
  const planning::HandModel hand = planning::handModel(*robot(), robot()->armNamed("right"));
  std::size_t grasps = 0;
  for (auto _ : state) grasps = planning::planGrasps(can, hand).grasps.size();
  state.counters["triangles"] = static_cast<double>(can.mesh->triangles.size());
  state.counters["grasps"] = static_cast<double>(grasps);
}
BENCHMARK(BM_GraspsOf1000TriangleCylinder)->Unit(benchmark::kMillisecond);

void BM_GraspsOfTheDefaultBox(benchmark::State& state) {
  const planning::ObjectModel box = planning::loadObject(kDatasets + "/objects/box_5x5x10.obj");
  const planning::HandModel hand = planning::handModel(*robot(), robot()->armNamed("right"));
  std::size_t grasps = 0;
  for (auto _ : state) grasps = planning::planGrasps(box, hand).grasps.size();
  state.counters["grasps"] = static_cast<double>(grasps);
}
BENCHMARK(BM_GraspsOfTheDefaultBox)->Unit(benchmark::kMillisecond);

struct DefaultCell {
  geometry::Scene scene = geometry::readScene(kDatasets + "/cells/paper_cell/scene.json");
  geometry::CollisionWorld world{robot(), geometry::environmentOf(scene)};
  planning::ObjectModel box = planning::loadObject(kDatasets + "/objects/box_5x5x10.obj");
  planning::PlacementPlanner planner{box, planning::stablePoses(box), scene, world};
};

void BM_PlacementsOnTheDefaultScene(benchmark::State& state) {
  const DefaultCell cell;
  std::size_t placements = 0;
  for (auto _ : state) placements = cell.planner.everywhere().size();
  state.counters["placements"] = static_cast<double>(placements);
}
BENCHMARK(BM_PlacementsOnTheDefaultScene)->Unit(benchmark::kMillisecond);

// Every candidate of a target in the middle of the table, against every grasp, both finger
// orders, both arms: IK, then collision checks with the object in the hand and at the pre-grasp.
void BM_ReachableGraspsAtATarget(benchmark::State& state) {
  const DefaultCell cell;
  const auto grasps = planning::planGrasps(cell.box, planning::handModel(*robot(), robot()->armNamed("right"))).grasps;
  const auto placements = cell.planner.forTarget(planning::parsePlacementTarget("surface=table,x=0.30,y=-0.05"));
  std::size_t reachable = 0;
  for (auto _ : state) reachable = planning::reachableGrasps(cell.world, cell.box, grasps, placements).size();
  state.counters["placements"] = static_cast<double>(placements.size());
  state.counters["grasps"] = static_cast<double>(grasps.size());
  state.counters["reachable_triples"] = static_cast<double>(reachable);
}
BENCHMARK(BM_ReachableGraspsAtATarget)->Unit(benchmark::kMillisecond)->Iterations(3);

// One edge of the manipulation graph in the default cell: the right hand from inside its cage,
// over the cage wall, to the middle of the table (straight line collides; SBL and shortcuts).
void BM_MotionPlanOverTheCageWall(benchmark::State& state) {
  const DefaultCell cell;
  const auto& robot_model = *robot();
  const geometry::ArmIkSolver solver(robot_model, "right");
  auto handAt = [&](const Eigen::Vector3d& p) {
    return solver.solve(planning::topDownGrasp(p, std::numbers::pi / 2), {robot_model.defaultConfiguration()})
        .solutions.front();
  };
  const Eigen::VectorXd start = handAt({0.28, -0.28, -0.12}), goal = handAt({0.30, -0.05, -0.12});
  planning::SblMotionPlanner planner(cell.world);
  planning::MotionRequest request;
  request.variables = robot_model.groupNamed("rarm").variables;
  request.time_limit = 5.0;
  planning::MotionResult r;
  for (auto _ : state) r = planner.plan(start, goal, request);
  state.counters["waypoints"] = static_cast<double>(r.path.size());
  state.counters["collision_checks"] = r.collision_checks;
  state.counters["planned"] = r.status == planning::MotionStatus::kPlanned;
}
BENCHMARK(BM_MotionPlanOverTheCageWall)->Unit(benchmark::kMillisecond);

// The manipulation graph on the paper's tasks (issue 5 target: median under 1 s; the paper took
// 60-120 s): task setup (grasps, placements, intermediate places) plus planning, per repetition,
// with the phases and collision checks as counters; then the paper-faithful configuration
// (depth-first search, then the merge optimiser) on the same task, with its re-grasps.
void BM_PlanTask(benchmark::State& state, const char* task, planning::SearchMode mode) {
  planning::ManipulationOptions options;
  options.mode = mode;
  planning::ManipulationResult result;
  double setup_seconds = 0;
  for (auto _ : state) {
    const planning::TaskSetup setup = planning::setUpTask(planning::readTask(kDatasets + "/tasks/" + task + ".json"));
    result = planning::planManipulation(setup.problem, options);
    setup_seconds = setup.seconds;
  }
  const auto& s = result.stats;
  state.counters["found"] = result.found;
  state.counters["regrasps"] = s.regrasps;
  state.counters["before_merge"] = s.regrasps_before_merge;
  state.counters["setup_s"] = setup_seconds;
  state.counters["nodes_s"] = s.seconds_nodes;
  state.counters["edges_s"] = s.seconds_edges;
  state.counters["search_s"] = s.seconds_search;
  state.counters["merge_s"] = s.seconds_merge;
  state.counters["edges_planned"] = s.edges_planned;
  state.counters["checks"] = s.collision_checks;
}

// The two-hand tasks (issue 17 target: median under 3 s on one core; run under `taskset -c 0`):
// the task's own options (its hands), a new seed each repetition, with the plan's style.
void BM_PlanTwoHandTask(benchmark::State& state, const char* task) {
  static std::uint64_t seed = 0;
  const planning::Task t = planning::readTask(kDatasets + "/tasks/" + task + ".json");
  planning::ManipulationOptions options = planning::manipulationOptions(t);
  options.seed = ++seed;
  planning::ManipulationResult result;
  for (auto _ : state) {
    const planning::TaskSetup setup = planning::setUpTask(t);
    result = planning::planManipulation(setup.problem, options);
  }
  state.counters["found"] = result.found;
  state.counters["bimanual"] = result.plan.style.rfind("bimanual", 0) == 0;
  state.counters["regrasps"] = result.stats.regrasps;
  state.counters["edges_planned"] = result.stats.edges_planned;
}

// The sound segment check against the sampled one it replaced (a collision check every 0.01 rad
// of the largest joint change), on the same segments of task 2's plan in its cell, the robot
// alone: /0 the plan's own segments (what the planner checks), /1 the chords the controller is
// sent (a point every 0.05 s of the timed path: what the motion check checks). Per segment.
struct PlanSegments {
  planning::TaskSetup setup;
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> planned, executed;
};

const PlanSegments& task2Segments() {
  static const PlanSegments segments = [] {
    PlanSegments s{
        planning::setUpTask(planning::readTask(kDatasets + "/tasks/task2_right_cage_to_left_box.json")), {}, {}};
    const planning::ManipulationResult r = planning::planManipulation(s.setup.problem, {});
    const execution::TimingLimits limits = execution::timingLimits(*s.setup.robot);
    for (const auto& step : r.plan.steps) {
      for (std::size_t k = 1; k < step.path.size(); ++k) s.planned.emplace_back(step.path[k - 1], step.path[k]);
      const auto points = execution::executedPoints(execution::parameterize(step.path, limits), 0.05);
      for (std::size_t k = 1; k < points.size(); ++k) s.executed.emplace_back(points[k - 1].second, points[k].second);
    }
    return s;
  }();
  return segments;
}

const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& segmentsOf(const benchmark::State& state) {
  return state.range(0) == 0 ? task2Segments().planned : task2Segments().executed;
}

void BM_SegmentCheckSound(benchmark::State& state) {
  const PlanSegments& s = task2Segments();
  const auto& segments = segmentsOf(state);
  geometry::CollisionData data(*s.setup.world);
  std::size_t configurations = 0, distances = 0, unproved = 0, refused = 0;
  for (auto _ : state) {
    for (const auto& [a, b] : segments) {
      const geometry::SegmentCheck r = geometry::checkSegment(*s.setup.world, data, a, b);
      configurations += static_cast<std::size_t>(r.configurations);
      distances += static_cast<std::size_t>(r.distance_queries);
      unproved += static_cast<std::size_t>(r.unproved);
      refused += !r.free;
    }
  }
  const double n = static_cast<double>(state.iterations() * segments.size());
  state.counters["segments"] = static_cast<double>(segments.size());
  state.counters["s_per_segment"] = benchmark::Counter(n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["configurations"] = static_cast<double>(configurations) / n;
  state.counters["distance_queries"] = static_cast<double>(distances) / n;
  state.counters["unproved"] = static_cast<double>(unproved) / n;
  state.counters["refused"] = static_cast<double>(refused) / n;
}
BENCHMARK(BM_SegmentCheckSound)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_SegmentCheckSampled(benchmark::State& state) {
  const PlanSegments& s = task2Segments();
  const auto& segments = segmentsOf(state);
  geometry::CollisionData data(*s.setup.world);
  std::size_t checks = 0;
  for (auto _ : state) {
    for (const auto& [a, b] : segments) {
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / 0.01)));
      for (int k = 1; k <= n; ++k) {
        ++checks;
        if (geometry::checkCollision(*s.setup.world, data, a + (b - a) * (double(k) / n)).collision) break;
      }
    }
  }
  const double n = static_cast<double>(state.iterations() * segments.size());
  state.counters["segments"] = static_cast<double>(segments.size());
  state.counters["s_per_segment"] = benchmark::Counter(n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["configurations"] = static_cast<double>(checks) / n;
}
BENCHMARK(BM_SegmentCheckSampled)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

double p90(const std::vector<double>& v) {
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  return s[static_cast<std::size_t>(0.9 * static_cast<double>(s.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  for (const char* task :
       {"task1_right_cage_to_table", "task2_right_cage_to_left_box", "task3_tray_to_box_upside_down"}) {
    benchmark::RegisterBenchmark((std::string("BM_PlanTask/fewest_regrasps/") + task).c_str(), BM_PlanTask, task,
                                 planning::SearchMode::kFewestRegrasps)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1)
        ->Repetitions(10)
        ->ReportAggregatesOnly(true)
        ->ComputeStatistics("p90", p90);
    benchmark::RegisterBenchmark((std::string("BM_PlanTask/paper_depth_first/") + task).c_str(), BM_PlanTask, task,
                                 planning::SearchMode::kDepthFirst)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1)
        ->Repetitions(3)
        ->ReportAggregatesOnly(true);
  }
  for (const char* task : {"task4_tray_to_shelf", "task5_heavy_box_across_table"}) {
    benchmark::RegisterBenchmark((std::string("BM_PlanTwoHandTask/") + task).c_str(), BM_PlanTwoHandTask, task)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1)
        ->Repetitions(20)
        ->ReportAggregatesOnly(true)
        ->ComputeStatistics("p90", p90);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
