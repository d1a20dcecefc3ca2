// The findings against the motion check, each on a plan and a cell of the test's own making: an
// object pressed into its support, a hand that opens mid-carry, a release in the air, a hand
// that closes on nothing, a gapped plan, a fresh run from elsewhere, an arm that is none of the
// robot's. Each is refused before anything moves, with its reason; the sound plan passes.

#include <gtest/gtest.h>

#include <fstream>

#include "execution/dry_run_controller.h"
#include "execution/executor.h"
#include "execution/motion_check.h"
#include "geometry/errors.h"
#include "geometry/scene.h"
#include "test_meshes.h"
#include "test_plans.h"
#include "test_support.h"

namespace cellplan::execution {
namespace {

using test::hironx;

// The test plan's table: its top at z = -0.24, where the 5 x 5 x 10 cm box stands (its centre at
// -0.19), an obstacle and a support surface both.
geometry::Scene tableCell() {
  geometry::Scene scene;
  geometry::TriangleMesh top = test::boxMesh({0.6, 1.2, 0.04});
  for (auto& v : top.vertices) v += Eigen::Vector3d(0.45, 0.0, -0.26);
  scene.obstacles.push_back({"table", "convex", "table.obj", std::make_shared<const geometry::TriangleMesh>(top)});
  scene.support_surfaces.push_back(test::tableSurface(-0.24));
  return scene;
}

planning::Plan withBox(planning::Plan plan) {
  plan.object = planning::Plan::Object{test::datasetsDir() / "objects/box_5x5x10.obj", 1.0,
                                       geometry::Pose(Eigen::Translation3d(0.30, -0.25, -0.19))};
  return plan;
}

// The message of checkPlan's refusal, or "" when the plan passes.
std::string refusal(const planning::Plan& plan, const geometry::Scene* scene, int* code = nullptr,
                    std::size_t* step = nullptr) {
  const MotionChecker checker(hironx(), scene, plan.object ? &*plan.object : nullptr);
  try {
    checkPlan(checker, plan, timingLimits(*hironx()), 0.05, 0, step);
    return "";
  } catch (const ControllerError& e) {
    if (code) *code = e.code();
    return e.what();
  }
}

int hand(const char* group) { return hironx()->groupNamed(group).variables.front(); }

TEST(PlanSoundness, ThePickAndPlaceOnItsTablePasses) {
  const geometry::Scene cell = tableCell();
  EXPECT_EQ(refusal(withBox(test::rightPickAndPlace(*hironx())), &cell), "");
}

TEST(PlanSoundness, AnObjectPressedIntoItsSupportIsACollision) {
  const geometry::Scene cell = tableCell();
  // Put down 17.5 mm lower than it stood: into the table.
  int code = 0;
  const std::string why = refusal(withBox(test::rightPickAndPlace(*hironx(), -0.0175)), &cell, &code);
  EXPECT_EQ(code, ControllerError::kCollision) << why;
  EXPECT_NE(why.find("box_5x5x10 collides with table"), std::string::npos) << why;
  EXPECT_EQ(why.rfind("step 5 (approach)", 0), 0u) << why;
  // 0.5 mm lower is within the contact tolerance: resting on it.
  EXPECT_EQ(refusal(withBox(test::rightPickAndPlace(*hironx(), -0.0005)), &cell), "");
}

TEST(PlanSoundness, AHandThatOpensMidCarryDropsTheObject) {
  const geometry::Scene cell = tableCell();
  planning::Plan plan = withBox(test::rightPickAndPlace(*hironx()));
  // The transfer's middle: the hand opens by 10 mm and closes again.
  auto& path = plan.steps[4].path;
  ASSERT_EQ(path.size(), 2u);
  Eigen::VectorXd middle = 0.5 * (path.front() + path.back());
  middle[hand("rhand")] += 0.005;
  path = {Eigen::VectorXd(path.front()), middle, Eigen::VectorXd(path.back())};
  int code = 0;
  const std::string why = refusal(plan, &cell, &code);
  EXPECT_EQ(code, ControllerError::kDrop) << why;
  EXPECT_EQ(why.rfind("step 4 (transfer): the right hand opens 10.0 mm wider", 0), 0u) << why;
}

TEST(PlanSoundness, AReleaseInTheAirIsADrop) {
  const geometry::Scene cell = tableCell();
  int code = 0;
  const std::string why = refusal(withBox(test::rightPickAndPlace(*hironx(), 0.03)), &cell, &code);
  EXPECT_EQ(code, ControllerError::kDrop) << why;
  EXPECT_EQ(why.rfind("step 6 (release): the object is let go 30.0 mm above table", 0), 0u) << why;
  // Without a scene nothing can show what holds it up: refused too, saying so.
  const std::string blind = refusal(withBox(test::rightPickAndPlace(*hironx())), nullptr);
  EXPECT_NE(blind.find("names no scene"), std::string::npos) << blind;
}

TEST(PlanSoundness, AHandThatClosesOnNothingDoesNotHoldIt) {
  const geometry::Scene cell = tableCell();
  planning::Plan plan = withBox(test::rightPickAndPlace(*hironx()));
  // The box stands 6 cm to the side of where the hand closes.
  plan.object->initial.translation().y() += 0.06;
  int code = 0;
  const std::string why = refusal(plan, &cell, &code);
  EXPECT_EQ(code, ControllerError::kDrop) << why;
  EXPECT_NE(why.find("step 2 (grasp): the right hand closes, but RHAND_FINGER"), std::string::npos) << why;
  // Closed 20 mm short of the box's sides (at 70 mm on a 50 mm box): not on it either.
  planning::Plan loose = withBox(test::rightPickAndPlace(*hironx()));
  for (std::size_t i = 2; i < 7; ++i)
    for (auto& q : loose.steps[i].path) q[hand("rhand")] = std::max(q[hand("rhand")], 0.035);
  const std::string loose_why = refusal(loose, &cell);
  EXPECT_NE(loose_why.find("does not hold it"), std::string::npos) << loose_why;
}

TEST(PlanSoundness, AReleaseByAHandThatHoldsNothingIsRefused) {
  const geometry::Scene cell = tableCell();
  planning::Plan plan = withBox(test::rightPickAndPlace(*hironx()));
  plan.steps[6].arm = "left";
  EXPECT_NE(refusal(plan, &cell).find("step 6 (release): the left hand lets go of an object it does not hold"),
            std::string::npos);
}

TEST(PlanSoundness, AGappedPlanMovesNothing) {
  const geometry::Scene cell = tableCell();
  planning::Plan plan = withBox(test::rightPickAndPlace(*hironx()));
  plan.steps[5].path.front()[hironx()->groupNamed("rarm").variables[2]] += 0.3;
  int code = 0;
  std::size_t step = 99;
  const std::string why = refusal(plan, &cell, &code, &step);
  EXPECT_EQ(code, ControllerError::kGap) << why;
  EXPECT_EQ(step, 5u);
  EXPECT_EQ(why.rfind("step 5 (approach): starts 0.3000 rad from where step 4 ended", 0), 0u) << why;
  // Run: refused whole, nothing sent.
  DryRunController controller(*hironx(), plan.steps.front().path.front());
  const MotionChecker checker(hironx(), &cell, &*plan.object);
  const ExecutionResult r = executePlan(checker, plan, controller, ExecutionOptions{}, {});
  EXPECT_TRUE(r.refused);
  EXPECT_EQ(r.steps_done, 0u);
  EXPECT_LT((controller.jointAngles() - plan.steps.front().path.front()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PlanSoundness, AFreshRunFromElsewhereIsNotBridged) {
  const planning::Plan plan = test::rightPickAndPlace(*hironx());
  Eigen::VectorXd elsewhere = plan.steps.front().path.front();
  elsewhere[hironx()->groupNamed("rarm").variables[0]] += 0.04;
  DryRunController controller(*hironx(), elsewhere);
  const ExecutionResult r = executePlan(MotionChecker(hironx(), nullptr), plan, controller, ExecutionOptions{}, {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.steps_done, 0u);
  EXPECT_NE(r.reason.find("the robot is not where step 0 starts: RARM_JOINT0"), std::string::npos) << r.reason;
}

TEST(PlanSoundness, AnArmThatIsNoneOfTheRobotsIsBadInput) {
  const test::TempDir dir("plan_arm");
  planning::Plan plan = test::rightPickAndPlace(*hironx());
  planning::writePlan(dir.path() / "plan.json", *hironx(), plan);
  plan.steps[3].arm = "third";
  planning::writePlan(dir.path() / "third.json", *hironx(), plan);
  EXPECT_NO_THROW(planning::readPlan(dir.path() / "plan.json", *hironx()));
  try {
    planning::readPlan(dir.path() / "third.json", *hironx());
    FAIL() << "an arm \"third\" was read";
  } catch (const geometry::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("step 3: arm \"third\" is none of the robot's arms (right, left)"),
              std::string::npos)
        << e.what();
  }
}

// The dry run, with the hand widths it is sent.
class RecordingController : public DryRunController {
 public:
  using DryRunController::DryRunController;
  void setHandWidth(const std::string& hand, double width, double tm) override {
    widths.emplace_back(hand, width);
    DryRunController::setHandWidth(hand, width, tm);
  }
  std::vector<std::pair<std::string, double>> widths;
};

// A resume in the middle of a grasp, the hand half closed on the box: it closes on from there; it
// is never opened to where the step started.
TEST(PlanSoundness, AResumeInAGraspDoesNotReopenTheHand) {
  const geometry::Scene cell = tableCell();
  const planning::Plan plan = withBox(test::rightPickAndPlace(*hironx()));
  const auto& grasp = plan.steps[2].path;  // the hand 80 -> 50 mm
  const Eigen::VectorXd half = 0.5 * (grasp.front() + grasp.back());
  RecordingController controller(*hironx(), half);
  ExecutionOptions options;
  options.resume_from = 2;
  options.resume = true;
  const MotionChecker checker(hironx(), &cell, &*plan.object);
  const ExecutionResult r = executePlan(checker, plan, controller, options, {});
  ASSERT_TRUE(r.ok) << r.reason;
  ASSERT_FALSE(controller.widths.empty());
  EXPECT_EQ(controller.widths.front().first, "rhand");
  EXPECT_NEAR(controller.widths.front().second, 2.0 * grasp.back()[hand("rhand")], 1e-9);  // closing on
}

}  // namespace
}  // namespace cellplan::execution
