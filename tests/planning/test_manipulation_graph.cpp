// The manipulation graph on the paper's tasks in the default cell: the style each needs, every
// path re-checked by an independent replay at a finer resolution, the re-grasp count against an
// exhaustive search, and the tasks with no plan.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "geometry/errors.h"
#include "geometry/kinematics.h"
#include "planning/grasp_reachability.h"
#include "planning/plan_replay.h"
#include "planning/task_planner.h"
#include "test_meshes.h"
#include "test_support.h"

namespace cellplan::planning {
namespace {

std::filesystem::path taskFile(const std::string& name) { return test::datasetsDir() / "tasks" / (name + ".json"); }

void writeObj(const geometry::TriangleMesh& mesh, const std::filesystem::path& file) {
  std::ofstream obj(file);
  for (const auto& v : mesh.vertices) obj << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : mesh.triangles) obj << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
}

struct Planned {
  TaskSetup setup;
  ManipulationResult result;
};

Planned planTask(const std::string& name, ManipulationOptions options = {}) {
  Planned p{setUpTask(readTask(taskFile(name))), {}};
  p.result = planManipulation(p.setup.problem, options);
  return p;
}

class PaperTask : public ::testing::TestWithParam<std::string> {};

TEST_P(PaperTask, PlanIsFoundAndSurvivesAnIndependentFinerReplay) {
  const Planned p = planTask(GetParam());
  ASSERT_TRUE(p.result.found) << p.result.reason;
  Replay replay{p.setup, {}, 0};
  EXPECT_TRUE(replay.run(p.result.plan)) << replay.failure;
  std::printf("[ %s ] style %s, %d re-grasps, %zu steps, %d configurations replayed\n", GetParam().c_str(),
              p.result.plan.style.c_str(), p.result.stats.regrasps, p.result.plan.steps.size(), replay.configurations);
  // The plan starts and ends at home, and each step starts where the one before ended.
  EXPECT_TRUE(p.result.plan.steps.front().path.front().isApprox(p.setup.problem.home));
  EXPECT_TRUE(p.result.plan.steps.back().path.back().isApprox(p.setup.problem.home));
  for (std::size_t k = 1; k < p.result.plan.steps.size(); ++k)
    EXPECT_TRUE(p.result.plan.steps[k].path.front().isApprox(p.result.plan.steps[k - 1].path.back(), 1e-9))
        << "step " << k;
}

INSTANTIATE_TEST_SUITE_P(Tasks, PaperTask,
                         ::testing::Values("task1_right_cage_to_table", "task2_right_cage_to_left_box",
                                           "task3_tray_to_box_upside_down"));

TEST(ManipulationGraph, Task1IsTheRightHandAlone) {
  const Planned p = planTask("task1_right_cage_to_table");
  ASSERT_TRUE(p.result.found);
  EXPECT_EQ(p.result.plan.style, "right");
  EXPECT_EQ(p.result.stats.regrasps, 0);
}

// The left box is beyond the right arm's reach with the chest still: turning the chest, the right
// arm takes the object there alone; with the chest held, the hands change once.
TEST(ManipulationGraph, Task2TurnsTheChestOrChangesHandsOnce) {
  const Planned turned = planTask("task2_right_cage_to_left_box");
  ASSERT_TRUE(turned.result.found) << turned.result.reason;
  EXPECT_EQ(turned.result.stats.regrasps, 0);
  const int chest = turned.setup.robot->arms().front().base_variables.front();
  double turn = 0;
  for (const auto& step : turned.result.plan.steps)
    for (const auto& q : step.path) turn = std::max(turn, std::abs(q[chest]));
  EXPECT_GT(turn, 0.1) << "the right arm reached the left box without turning the chest";

  ManipulationOptions still;
  still.turn_chest = false;
  const Planned p = planTask("task2_right_cage_to_left_box", still);
  ASSERT_TRUE(p.result.found) << p.result.reason;
  EXPECT_TRUE(p.result.plan.style == "handover" || p.result.plan.style == "place-regrasp") << p.result.plan.style;
  EXPECT_EQ(p.result.stats.regrasps, 1);
  for (const auto& step : p.result.plan.steps)
    for (const auto& q : step.path) EXPECT_NEAR(q[chest], p.setup.problem.home[chest], 1e-12);
  Replay replay{p.setup, {}, 0};
  EXPECT_TRUE(replay.run(p.result.plan)) << replay.failure;
}

// The both-hands components hold nodes: in the air, and a hand-over goes through that state
// (Fig. 10), its step naming both grasps; and at a placement, for an object long enough for two
// hands (a 24 cm bar across the table; two hands on the 10 cm box collide at the wrists).
TEST(ManipulationGraph, BothHandsComponentsAreLive) {
  ManipulationOptions still;
  still.turn_chest = false;
  still.styles = {"handover"};
  const Planned p = planTask("task2_right_cage_to_left_box", still);
  ASSERT_TRUE(p.result.found) << p.result.reason;
  EXPECT_GT(p.result.stats.component_nodes[9], 0) << "no hold in the air with both hands";
  EXPECT_EQ(p.result.plan.style, "handover");
  ASSERT_NE(std::find(p.result.path.begin(), p.result.path.end(), componentName(9)), p.result.path.end());
  bool named_both = false;
  for (const auto& step : p.result.plan.steps)
    named_both |= step.kind == StepKind::kHandover && step.grasp && step.other_grasp;
  EXPECT_TRUE(named_both);
  Replay replay{p.setup, {}, 0};
  EXPECT_TRUE(replay.run(p.result.plan)) << replay.failure;

  const auto dir = std::filesystem::temp_directory_path() / ("cellplan_bar_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  writeObj(test::boxMesh({0.04, 0.04, 0.24}), dir / "bar.obj");
  Task task = readTask(taskFile("task1_right_cage_to_table"));
  task.object_mesh = dir / "bar.obj";
  task.initial_pose = geometry::poseFromXyzRpy({0.27, 0.0, -0.18}, {M_PI / 2, 0, 0});  // lying across, in front
  Planned bar{setUpTask(task), {}};
  bar.result = planManipulation(bar.setup.problem, {});
  const auto& sizes = bar.result.stats.component_nodes;
  for (int c = 0; c < kComponents; ++c)
    std::printf("  %3d holds in %s\n", sizes[static_cast<std::size_t>(c)], componentName(c).c_str());
  EXPECT_GT(sizes[2], 0) << "no hold with both hands on the bar where it lies";
  std::filesystem::remove_all(dir);
}

// A 16-sided cylinder standing in the cage, to the table with no face given: every stable pose at
// the target is a candidate, so the upright one, which the right hand carries there without a
// re-grasp, is found (with 8 candidates kept it was laid on its side with 2 hand-overs).
TEST(ManipulationGraph, CylinderFromTheCageNeedsNoRegrasp) {
  const auto dir = std::filesystem::temp_directory_path() / ("cellplan_cylinder_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  writeObj(test::cylinderMesh(0.025, 0.1, 16), dir / "cylinder.obj");
  Task task = readTask(taskFile("task1_right_cage_to_table"));
  task.object_mesh = dir / "cylinder.obj";
  task.initial_pose = geometry::poseFromXyzRpy({0.28, -0.28, -0.2}, {0, 0, 0});  // standing on the cage floor
  Planned p{setUpTask(task), {}};
  p.result = planManipulation(p.setup.problem, {});
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(p.result.found) << p.result.reason;
  std::printf("[ cylinder ] style %s, %d re-grasps, %d of %d target candidates evaluated\n",
              p.result.plan.style.c_str(), p.result.stats.regrasps, p.result.stats.targets_evaluated,
              p.result.stats.targets_total);
  EXPECT_EQ(p.result.stats.regrasps, 0);
  EXPECT_GT(p.result.stats.targets_total, 8);
  Replay replay{p.setup, {}, 0};
  EXPECT_TRUE(replay.run(p.result.plan)) << replay.failure;
}

TEST(ManipulationGraph, StylesAreHonouredAndUnknownOnesRefused) {
  ManipulationOptions regrasp;
  regrasp.turn_chest = false;
  regrasp.styles = {"place-regrasp"};
  const Planned p = planTask("task2_right_cage_to_left_box", regrasp);
  if (p.result.found)
    EXPECT_EQ(p.result.plan.style, "place-regrasp");
  else
    EXPECT_FALSE(p.result.reason.empty());
  ManipulationOptions left_only;
  left_only.styles = {"left"};
  const Planned l = planTask("task1_right_cage_to_table", left_only);
  EXPECT_FALSE(l.result.found) << "the left arm cannot reach into the right cage, yet planned " << l.result.plan.style;
  ManipulationOptions bad;
  bad.styles = {"juggle"};
  EXPECT_THROW(planTask("task1_right_cage_to_table", bad), geometry::InputError);
}

// The lazy search's re-grasp count against every edge planned and a breadth-first search by
// re-grasps, on a graph small enough to plan whole (the chest still, so that the hands change).
TEST(ManipulationGraph, FewestRegraspsEqualsTheExhaustiveMinimum) {
  for (const std::string task : {"task2_right_cage_to_left_box", "task3_tray_to_box_upside_down"}) {
    ManipulationOptions small;
    small.grasps_per_place = 2;
    small.pairs_per_place = 2;
    small.target_batch = 3;
    small.place_samples = 24;
    small.air_samples = 12;
    small.turn_chest = false;
    small.edge_time_limit = 0.1;
    small.time_limit = 120;
    TaskSetup setup = setUpTask(readTask(taskFile(task)));
    setup.problem.targets.resize(std::min<std::size_t>(setup.problem.targets.size(), 3));
    const ManipulationResult lazy = planManipulation(setup.problem, small);
    small.mode = SearchMode::kExhaustive;
    const ManipulationResult all = planManipulation(setup.problem, small);
    ASSERT_EQ(lazy.found, all.found) << task << ": " << lazy.reason << " / " << all.reason;
    if (!all.found) continue;
    std::printf("[ %s ] lazy %d re-grasps (%d edges planned), exhaustive %d (%d edges planned of %d)\n", task.c_str(),
                lazy.stats.regrasps, lazy.stats.edges_planned, all.stats.regrasps, all.stats.edges_planned,
                all.stats.edges);
    EXPECT_EQ(lazy.stats.regrasps, all.stats.regrasps) << task;
  }
}

TEST(ManipulationGraph, DepthFirstThenMergingAlsoPlans) {
  ManipulationOptions paper;
  paper.mode = SearchMode::kDepthFirst;
  const Planned p = planTask("task2_right_cage_to_left_box", paper);
  ASSERT_TRUE(p.result.found) << p.result.reason;
  EXPECT_LE(p.result.stats.regrasps, p.result.stats.regrasps_before_merge);
  Replay replay{p.setup, {}, 0};
  EXPECT_TRUE(replay.run(p.result.plan)) << replay.failure;
}

// The problem points into its set-up (the world, the object): a moved set-up keeps them valid.
TEST(TaskSetup, AMovedSetUpStillPointsToItsOwnObjectAndWorld) {
  TaskSetup first = setUpTask(readTask(taskFile("task1_right_cage_to_table")));
  const TaskSetup moved = std::move(first);
  EXPECT_EQ(moved.problem.object, moved.object.get());
  EXPECT_EQ(moved.problem.world, moved.world.get());
  const ManipulationResult r = planManipulation(moved.problem, {});
  EXPECT_TRUE(r.found) << r.reason;
}

TEST(ManipulationGraph, UnreachableTargetSaysSo) {
  const Planned p = planTask("task_unreachable_target");
  EXPECT_FALSE(p.result.found);
  EXPECT_NE(p.result.reason.find("no hand reaches the object at any of the"), std::string::npos) << p.result.reason;
}

}  // namespace
}  // namespace cellplan::planning
