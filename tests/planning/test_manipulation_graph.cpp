// The manipulation graph on the paper's tasks in the default cell: the style each needs, every
// path re-checked by an independent replay at a finer resolution, the re-grasp count against an
// exhaustive search, and the tasks with no plan.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>

#include "geometry/kinematics.h"
#include "planning/grasp_reachability.h"
#include "planning/task_planner.h"
#include "test_support.h"

namespace cellplan::planning {
namespace {

std::filesystem::path taskFile(const std::string& name) { return test::datasetsDir() / "tasks" / (name + ".json"); }

// Replays a plan as the robot would do it, tracking the object: resting where it is until a
// hand closes on it (grasp), held by that hand until it opens (release; in a hand-over the other
// hand has closed first, and takes it). Every configuration on every path, and every 0.005 rad
// between, must be within the joint limits and free of collision: robot with itself and the
// cell, the object with the robot (but the hand holding it) and, once more than the lift height
// from where it was taken or put, with the cell.
struct Replay {
  const TaskSetup& s;
  std::string failure;
  int configurations = 0;

  bool run(const Plan& plan) {
    const geometry::RobotModel& robot = *s.robot;
    geometry::KinematicsData kin(robot);
    geometry::CollisionData data(*s.world);
    const geometry::CollisionGeometry geometry = collisionGeometry(s.object);
    geometry::Pose T_world_object = s.task.initial_pose;
    std::optional<std::size_t> holder, second;  // arm indices
    geometry::Pose T_tcp_object = geometry::Pose::Identity();
    double support_z = T_world_object.translation().z();
    double destination_z = -1e9;  // where the hand holding it will put it down
    const auto arm = [&](const std::string& name) {
      for (std::size_t i = 0; i < robot.arms().size(); ++i)
        if (robot.arms()[i].name == name) return i;
      return std::size_t{0};
    };
    const auto tcp = [&](const Eigen::VectorXd& q, std::size_t a) {
      geometry::forwardKinematics(robot, q, kin);
      return kin.linkPose(robot.arms()[a].tcp);
    };
    for (std::size_t k = 0; k < plan.steps.size(); ++k) {
      const PlanStep& step = plan.steps[k];
      const Eigen::VectorXd& last = step.path.back();
      for (std::size_t w = 0; w + 1 <= step.path.size(); ++w) {
        const Eigen::VectorXd a = step.path[w], b = w + 1 < step.path.size() ? step.path[w + 1] : step.path[w];
        const int n = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / 0.005)));
        for (int i = 0; i <= n; ++i) {
          const Eigen::VectorXd q = a + (b - a) * (static_cast<double>(i) / n);
          ++configurations;
          if (auto v = robot.limitViolation(q, 1e-9)) return fail(k, step, *v);
          std::vector<geometry::MovableObject> objects;
          if (!holder) {
            objects.push_back({s.object.name, geometry, std::nullopt, T_world_object, {}, false});
          } else {
            geometry::MovableObject m{s.object.name, geometry, robot.arms()[*holder].tcp, T_tcp_object,
                                      handModel(robot, robot.arms()[*holder]).links, true};
            if (second) {
              const auto& more = handModel(robot, robot.arms()[*second]).links;
              m.touching_links.insert(m.touching_links.end(), more.begin(), more.end());
            }
            geometry::forwardKinematics(robot, q, kin);
            const double z = (kin.linkPose(robot.arms()[*holder].tcp) * T_tcp_object).translation().z();
            // Near a support (taking it off or putting it down) it touches it: skip the cell there.
            if (std::abs(z - support_z) < 0.031 || std::abs(z - destination_z) < 0.031) m.check_environment = false;
            objects.push_back(m);
          }
          const auto r = geometry::checkCollision(*s.world, data, q, objects);
          if (r.collision) return fail(k, step, r.pairs.empty() ? "collision" : r.pairs.front().body_a + " <-> " + r.pairs.front().body_b);
        }
      }
      // The object's state after the step.
      if (step.kind == StepKind::kGrasp) {
        holder = arm(step.arm);
        T_tcp_object = tcp(last, *holder).inverse() * T_world_object;
        destination_z = putDownHeight(plan, k, *holder, T_tcp_object);
      } else if (step.kind == StepKind::kHandover) {
        const std::size_t giving = holder.value_or(robot.arms().size());
        for (std::size_t a = 0; a < robot.arms().size(); ++a)
          if (a != giving) second = a;
      } else if (step.kind == StepKind::kRelease) {
        if (!holder) return fail(k, step, "a release with nothing held");
        T_world_object = tcp(last, *holder) * T_tcp_object;
        if (second) {  // the other hand has it now
          holder = second;
          second.reset();
          T_tcp_object = tcp(last, *holder).inverse() * T_world_object;
          support_z = -1e9;
          destination_z = putDownHeight(plan, k, *holder, T_tcp_object);
        } else {
          holder.reset();
          support_z = T_world_object.translation().z();
        }
      }
    }
    return true;
  }

  // The object's height where the hand holding it next lets go (the start of its release step).
  double putDownHeight(const Plan& plan, std::size_t k, std::size_t holder, const geometry::Pose& T_tcp_object) const {
    for (std::size_t j = k + 1; j < plan.steps.size(); ++j) {
      if (plan.steps[j].kind != StepKind::kRelease || plan.steps[j].arm != s.robot->arms()[holder].name) continue;
      geometry::KinematicsData kin(*s.robot);
      geometry::forwardKinematics(*s.robot, plan.steps[j].path.front(), kin);
      return (kin.linkPose(s.robot->arms()[holder].tcp) * T_tcp_object).translation().z();
    }
    return -1e9;
  }

  bool fail(std::size_t k, const PlanStep& step, const std::string& what) {
    failure = "step " + std::to_string(k) + " (" + std::string(toString(step.kind)) + ", " + step.arm + "): " + what;
    return false;
  }
};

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
    EXPECT_TRUE(p.result.plan.steps[k].path.front().isApprox(p.result.plan.steps[k - 1].path.back(), 1e-9)) << "step " << k;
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

TEST(ManipulationGraph, Task2ChangesHandsOnce) {
  const Planned p = planTask("task2_right_cage_to_left_box");
  ASSERT_TRUE(p.result.found);
  EXPECT_TRUE(p.result.plan.style == "handover" || p.result.plan.style == "place-regrasp") << p.result.plan.style;
  EXPECT_EQ(p.result.stats.regrasps, 1);
}

TEST(ManipulationGraph, Task3NeedsARegrasp) {
  const Planned p = planTask("task3_tray_to_box_upside_down");
  ASSERT_TRUE(p.result.found);
  EXPECT_GE(p.result.stats.regrasps, 1);
}

// The lazy search's re-grasp count against every edge planned and a breadth-first search by
// re-grasps, on a graph small enough to plan whole.
TEST(ManipulationGraph, FewestRegraspsEqualsTheExhaustiveMinimum) {
  for (const std::string task : {"task2_right_cage_to_left_box", "task3_tray_to_box_upside_down"}) {
    ManipulationOptions small;
    small.grasps_per_place = 2;
    small.edge_time_limit = 0.1;
    small.time_limit = 60;
    TaskSetup setup = setUpTask(readTask(taskFile(task)));
    setup.problem.targets.resize(std::min<std::size_t>(setup.problem.targets.size(), 3));
    setup.problem.intermediates.resize(std::min<std::size_t>(setup.problem.intermediates.size(), 2));
    setup.problem.air.resize(std::min<std::size_t>(setup.problem.air.size(), 2));
    const ManipulationResult lazy = planManipulation(setup.problem, small);
    small.mode = SearchMode::kExhaustive;
    const ManipulationResult all = planManipulation(setup.problem, small);
    ASSERT_EQ(lazy.found, all.found) << task;
    if (!all.found) continue;
    std::printf("[ %s ] lazy %d re-grasps (%d edges planned), exhaustive %d (%d edges planned of %d)\n", task.c_str(),
                lazy.stats.regrasps, lazy.stats.edges_planned, all.stats.regrasps, all.stats.edges_planned, all.stats.edges);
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

TEST(ManipulationGraph, UnreachableTargetSaysSoQuickly) {
  const auto start = std::chrono::steady_clock::now();
  const Planned p = planTask("task_unreachable_target");
  EXPECT_FALSE(p.result.found);
  EXPECT_NE(p.result.reason.find("no hand reaches the object at any of the"), std::string::npos) << p.result.reason;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

}  // namespace
}  // namespace cellplan::planning
