// Speed of the grasp and placement planners (issue 4 targets: grasps of a 1,000-triangle object
// under 50 ms, placements on the default scene's surfaces under 20 ms), and how many
// (grasp, placement, arm) triples the robot reaches. Run with scripts/bench.sh.

#include <benchmark/benchmark.h>

#include <numbers>

#include "geometry/robot_loader.h"
#include "geometry/scene.h"
#include "planning/grasp_planner.h"
#include "geometry/arm_ik.h"
#include "planning/grasp_reachability.h"
#include "planning/motion_planner.h"
#include "planning/reachability.h"
#include "planning/placement_planner.h"
#include "test_meshes.h"

namespace {

using namespace cellplan;

const std::string kDatasets = CELLPLAN_DATASETS_DIR;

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
    return solver.solve(planning::topDownGrasp(p, std::numbers::pi / 2), {robot_model.defaultConfiguration()}).solutions.front();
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

}  // namespace

BENCHMARK_MAIN();
