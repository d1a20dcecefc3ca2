// Two-hand carries: pairs of grasps for both hands, when an object needs both, and the tasks of
// datasets/tasks that both hands carry, planned with the hands' relative pose kept along every
// path (measured by FK at every configuration and between them, as the robot executes them).

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "geometry/collision_world.h"
#include "geometry/errors.h"
#include "planning/bimanual_grasps.h"
#include "planning/closed_chain.h"
#include "planning/edge_planner.h"
#include "planning/plan_replay.h"
#include "planning/task_planner.h"
#include "test_support.h"

namespace cellplan::planning {
namespace {

std::filesystem::path taskFile(const std::string& name) { return test::datasetsDir() / "tasks" / (name + ".json"); }

// The worst strain of the closed chain over a plan's steps while both hands hold the object (from
// a grasp of both hands, or the second hand closing on it, to a release): at every configuration of every path and
// every 0.002 rad of the straight joint-space segments between them, against the hands' relative pose where both closed
// on it. `moving` counts the steps that move it so.
ChainError chainAlong(const geometry::RobotModel& robot, const Plan& plan, int& moving) {
  geometry::KinematicsData kin(robot);
  const geometry::Arm& a = robot.arms().front();
  const geometry::Arm& b = robot.arms().back();
  std::optional<geometry::Pose> T_a_b;
  ChainError worst;
  moving = 0;
  for (const PlanStep& step : plan.steps) {
    if (step.kind == StepKind::kRelease) T_a_b.reset();
    if (T_a_b && !isHandAction(step.kind)) {
      ++moving;
      for (std::size_t w = 0; w + 1 < step.path.size(); ++w) {
        const Eigen::VectorXd& p = step.path[w];
        const Eigen::VectorXd& q = step.path[w + 1];
        const int n = std::max(1, static_cast<int>(std::ceil((q - p).cwiseAbs().maxCoeff() / 0.002)));
        for (int i = 0; i <= n; ++i)
          worst = worst.worst(chainError(*T_a_b, handsRelativePose(robot, kin, p + (q - p) * (double(i) / n), a, b)));
      }
    }
    if ((step.kind == StepKind::kGrasp && step.arm == "both") || step.kind == StepKind::kHandover)
      T_a_b = handsRelativePose(robot, kin, step.path.back(), a, b);
  }
  return worst;
}

TEST(GraspPairs, HeavyBoxPairsLieAcrossItsCentreOfMassAndShareItsWeightWithinEachArmsPayload) {
  const auto robot = test::hironx();
  ObjectOptions options;
  options.mass = 2.0;
  const ObjectModel box = loadObject(test::datasetsDir() / "objects/box_6x24x8.obj", options);
  const HandModel hand = handModel(*robot, robot->arms().front());
  const std::vector<Grasp> grasps = planGrasps(box, hand).grasps;
  const std::vector<GraspPair> pairs = planGraspPairs(box, hand, grasps, graspPairRequest(*robot, box));
  ASSERT_FALSE(pairs.empty());
  const Eigen::Vector3d com = box.mass.center_of_mass;
  for (const GraspPair& p : pairs) {
    const Eigen::Vector3d ca = grasps[static_cast<std::size_t>(p.first)].T_object_tcp.translation();
    const Eigen::Vector3d cb = grasps[static_cast<std::size_t>(p.second)].T_object_tcp.translation();
    EXPECT_LT((ca - com).dot(cb - com), 0.0) << "pair " << p.id << " on one side";
    EXPECT_LE(2.0 * std::max(p.share_first, 1 - p.share_first), 1.5 + 1e-9) << "pair " << p.id;
    // The lever rule checked by moments about the first grasp: the second hand bears the rest.
    EXPECT_NEAR((1 - p.share_first) * (cb - ca).squaredNorm(), (com - ca).dot(cb - ca), 1e-9);
    EXPECT_NEAR(p.distance, (cb - ca).norm(), 1e-12);
    // Two hands at once: the open hands at the grasps clear of each other (the fingers at least
    // a hand's thickness apart along the box, 24 cm long: no pair has both hands at one end).
    EXPECT_GT(p.distance, 0.05);
  }
  for (std::size_t i = 1; i < pairs.size(); ++i) EXPECT_GE(pairs[i - 1].score, pairs[i].score);
}

TEST(HandsRule, TheRobotFilesPayloadDecidesHowManyHandsCarry) {
  const auto& payload = test::hironx()->description().payload;
  ASSERT_TRUE(payload.has_value());
  EXPECT_DOUBLE_EQ(payload->arm_kg, 1.5);   // reference/hironx/README.md: 1.5 kg per arm
  EXPECT_DOUBLE_EQ(payload->both_kg, 3.0);  // and 3.0 kg with both
  EXPECT_EQ(handsFor(Hands::kAny, 0.2, payload).hands, Hands::kAny);
  const HandsRule heavy = handsFor(Hands::kAny, 2.0, payload);
  EXPECT_EQ(heavy.hands, Hands::kBoth);
  EXPECT_FALSE(heavy.too_heavy);
  EXPECT_NE(heavy.reason.find("1.5 kg"), std::string::npos) << heavy.reason;
  EXPECT_TRUE(handsFor(Hands::kAny, 3.5, payload).too_heavy);
  EXPECT_TRUE(handsFor(Hands::kOne, 2.0, payload).too_heavy);  // one hand asked, too heavy for one
  EXPECT_EQ(handsFor(Hands::kBoth, 0.2, payload).hands, Hands::kBoth);
  EXPECT_EQ(handsFor(Hands::kAny, 50.0, std::nullopt).hands, Hands::kAny);  // no payload said: mass decides nothing
  EXPECT_THROW(parseHands("three"), geometry::InputError);
}

struct Planned {
  TaskSetup setup;
  ManipulationResult result;
};

Planned planTask(const std::string& name, std::uint64_t seed = 1) {
  Task task = readTask(taskFile(name));
  task.options.seed = seed;
  Planned p{setUpTask(task), {}};
  p.result = planManipulation(p.setup.problem, manipulationOptions(task));
  return p;
}

class BimanualTask : public ::testing::TestWithParam<std::string> {};

TEST_P(BimanualTask, BothHandsCarryItOnAClosedChainThatHoldsAlongEveryPath) {
  const Planned p = planTask(GetParam());
  EXPECT_EQ(p.setup.problem.hands.hands, Hands::kBoth) << p.setup.problem.hands.reason;
  ASSERT_TRUE(p.result.found) << p.result.reason;
  EXPECT_EQ(p.result.plan.style.rfind("bimanual", 0), 0u) << p.result.plan.style;
  Replay replay{p.setup, {}, 0};
  EXPECT_TRUE(replay.run(p.result.plan)) << replay.failure;
  int moving = 0;
  const ChainError worst = chainAlong(*p.setup.robot, p.result.plan, moving);
  std::printf(
      "[ %s ] style %s, %zu steps, %d moved by both hands; the hands' relative pose strays at most %.4f mm, "
      "%.4f deg\n",
      GetParam().c_str(), p.result.plan.style.c_str(), p.result.plan.steps.size(), moving, worst.position * 1e3,
      worst.angle * 180 / M_PI);
  EXPECT_GE(moving, 3);  // lifted, carried, lowered
  EXPECT_TRUE(worst.within()) << worst.position << " m, " << worst.angle << " rad";
  EXPECT_TRUE(p.result.plan.steps.front().path.front().isApprox(p.setup.problem.home));
  EXPECT_TRUE(p.result.plan.steps.back().path.back().isApprox(p.setup.problem.home));
}

INSTANTIATE_TEST_SUITE_P(Tasks, BimanualTask, ::testing::Values("task4_tray_to_shelf", "task5_heavy_box_across_table"));

// A plan's motion time as the search costs it: each step's joint travel, and the hands' actions.
double planSeconds(const Plan& plan) {
  double s = 0.0;
  for (const PlanStep& step : plan.steps) s += motionSeconds(step.path) + (isHandAction(step.kind) ? kHandAction : 0.0);
  return s;
}

TEST(Bimanual, AnObjectOneHandCarriesGetsTheOneHandPlanWhenItIsTheCheaper) {
  // The box of task 5 at 0.3 kg, within one arm's payload: both kinds of hold compete.
  Task task = readTask(taskFile("task5_heavy_box_across_table"));
  task.object.mass = 0.3;
  const TaskSetup any = setUpTask(task);
  EXPECT_EQ(any.problem.hands.hands, Hands::kAny);
  ASSERT_FALSE(any.problem.grasp_pairs.empty());
  const ManipulationResult free = planManipulation(any.problem, manipulationOptions(task));
  ASSERT_TRUE(free.found) << free.reason;
  // Two-hand holds were there to compete (where it starts and at the target)...
  EXPECT_GT(free.stats.component_nodes[2], 0);  // initial placement, both hands
  EXPECT_GT(free.stats.component_nodes[8], 0);  // target placement, both hands
  // ...and the one-hand plan won on the same cost (re-grasps, then motion time) as the plan both
  // hands make of it when the task asks for them.
  EXPECT_TRUE(free.plan.style == "right" || free.plan.style == "left") << free.plan.style;
  task.options.hands = Hands::kBoth;
  const TaskSetup both = setUpTask(task);
  const ManipulationResult forced = planManipulation(both.problem, manipulationOptions(task));
  ASSERT_TRUE(forced.found) << forced.reason;
  EXPECT_EQ(forced.plan.style.rfind("bimanual", 0), 0u) << forced.plan.style;
  std::printf("one hand: %s, %d re-grasps, %.2f s of motion; both hands: %s, %d re-grasps, %.2f s\n",
              free.plan.style.c_str(), free.stats.regrasps, planSeconds(free.plan), forced.plan.style.c_str(),
              forced.stats.regrasps, planSeconds(forced.plan));
  EXPECT_TRUE(free.stats.regrasps < forced.stats.regrasps ||
              (free.stats.regrasps == forced.stats.regrasps && planSeconds(free.plan) <= planSeconds(forced.plan)));
}

TEST(Bimanual, ATwoHandObjectOneArmCannotReachHasNoPlanAndTheReasonSaysSo) {
  const Planned p = planTask("task_bimanual_one_arm_cannot_reach");
  EXPECT_FALSE(p.result.found);
  EXPECT_NE(p.result.reason.find("needs both hands"), std::string::npos) << p.result.reason;
  EXPECT_NE(p.result.reason.find("1.5 kg"), std::string::npos) << p.result.reason;
  EXPECT_NE(p.result.reason.find("where it is (right reaches a grasp there)"), std::string::npos) << p.result.reason;
}

}  // namespace
}  // namespace cellplan::planning
