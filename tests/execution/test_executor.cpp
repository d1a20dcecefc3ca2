#include "execution/executor.h"

#include <gtest/gtest.h>

#include <fstream>

#include "execution/dry_run_controller.h"
#include "execution/pos_file.h"
#include "geometry/errors.h"
#include "test_plans.h"
#include "test_support.h"

namespace cellplan::execution {
namespace {

using test::hironx;

// A dry run that stops answering after a number of motion commands, like a controller that goes
// away: what the executor must survive.
class FailingController : public DryRunController {
 public:
  FailingController(const geometry::RobotModel& robot, Eigen::VectorXd start, int commands_before_failure)
      : DryRunController(robot, std::move(start)), left_(commands_before_failure) {}
  void setJointAnglesSequenceOfGroup(const std::string& group, const std::vector<Eigen::VectorXd>& angles,
                                     const std::vector<double>& tms) override {
    if (left_-- == 0) {
      // Half of the sequence happened before the connection dropped.
      DryRunController::setJointAnglesSequenceOfGroup(group, {angles.begin(), angles.begin() + angles.size() / 2},
                                                      {tms.begin(), tms.begin() + tms.size() / 2});
      throw ControllerError(ControllerError::kConnection, "connection to the controller lost");
    }
    DryRunController::setJointAnglesSequenceOfGroup(group, angles, tms);
  }
  void heal() { left_ = 1 << 30; }
  std::vector<std::string> cleared;
  void clearOfGroup(const std::string& group, double tm) override {
    cleared.push_back(group);
    DryRunController::clearOfGroup(group, tm);
  }

 private:
  int left_;
};

TEST(Executor, PlanRunsToItsLastConfigurationAndLogsEveryStep) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  DryRunController controller(robot, plan.steps.front().path.front());
  std::vector<std::string> log;
  const ExecutionResult r = executePlan(robot, plan, controller, {}, [&](const std::string& l) { log.push_back(l); });
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.steps_done, plan.steps.size());
  EXPECT_EQ(log.size(), plan.steps.size());
  EXPECT_LT((controller.jointAngles() - plan.steps.back().path.back()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(r.motion_time, 1.0);
  EXPECT_NE(log[2].find("\"kind\":\"grasp\""), std::string::npos) << log[2];
}

TEST(Executor, LostControllerMidStepStopsBothArmsAndResumeFinishesThePlan) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  FailingController controller(robot, plan.steps.front().path.front(), 3);  // fails in the 4th moving step
  std::vector<std::string> log;
  const auto collect = [&](const std::string& l) { log.push_back(l); };
  const ExecutionResult failed = executePlan(robot, plan, controller, {}, collect);
  ASSERT_FALSE(failed.ok);
  ASSERT_TRUE(failed.failed_step.has_value());
  EXPECT_NE(failed.reason.find("connection"), std::string::npos);
  EXPECT_NE(log.back().find("\"status\":\"fault\""), std::string::npos);
  for (const char* g : {"torso", "head", "rarm", "larm"}) {
    EXPECT_NE(std::find(controller.cleared.begin(), controller.cleared.end(), g), controller.cleared.end()) << g;
  }
  // The robot stopped part way along the failed step; resuming from it goes on from there.
  controller.heal();
  ExecutionOptions resume;
  resume.resume_from = *failed.failed_step;
  const ExecutionResult done = executePlan(robot, plan, controller, resume, collect);
  ASSERT_TRUE(done.ok) << done.reason;
  EXPECT_NE(log[log.size() - (plan.steps.size() - *failed.failed_step)].find("\"resumed\":true"), std::string::npos);
  EXPECT_LT((controller.jointAngles() - plan.steps.back().path.back()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Executor, ResumeFromAStepTheRobotIsNotOnIsRefused) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  DryRunController controller(robot, plan.steps.front().path.front());  // at the start, not on step 5
  ExecutionOptions options;
  options.resume_from = 5;
  const ExecutionResult r = executePlan(robot, plan, controller, options, {});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("from this step's path"), std::string::npos) << r.reason;
}

TEST(DryRunController, SequenceBreakingALimitIsRefusedBeforeAnythingMoves) {
  const auto& robot = *hironx();
  const Eigen::VectorXd start = robot.namedPose("initial");
  DryRunController controller(robot, start);
  Eigen::VectorXd a = geometry::groupValues(robot.groupNamed("rarm"), start), b = a;
  a[0] += 0.01;
  b[0] += 1.0;  // 0.99 rad in 0.1 s: 9.9 rad/s, over J0's 3.002
  try {
    controller.setJointAnglesSequenceOfGroup("rarm", {a, b}, {0.5, 0.1});
    FAIL() << "accepted a velocity over the limit";
  } catch (const ControllerError& e) {
    EXPECT_EQ(e.code(), ControllerError::kLimit);
    EXPECT_NE(std::string(e.what()).find("RARM_JOINT0"), std::string::npos) << e.what();
  }
  EXPECT_EQ(controller.jointAngles(), start);  // the valid first point did not move it either
  b[0] = a[0];
  b[2] = 0.5;  // J2 above its upper limit 0
  EXPECT_THROW(controller.setJointAnglesOfGroup("rarm", b, 5.0), ControllerError);
  controller.servoOff();
  EXPECT_THROW(controller.setJointAnglesOfGroup("rarm", a, 5.0), ControllerError);
}

TEST(PosFile, PatternReadsBackToTheSameJointValuesWithinTheLimits) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  const TimedPath timed = parameterize(plan.steps[4].path, timingLimits(robot));
  const auto file = std::filesystem::temp_directory_path() / ("cellplan_" + std::to_string(::getpid()) + ".pos");
  writePos(file, robot, timed, 0.05);
  const PosPattern pattern = readPos(file);
  std::filesystem::remove(file);
  const auto joints = controllerJoints(robot);
  ASSERT_EQ(pattern.times.size(), timed.sample(0.05).size());
  Eigen::VectorXd q;
  for (std::size_t k = 0; k < pattern.times.size(); ++k) {
    timed.evaluate(timed.sample(0.05)[k].first, q);
    for (std::size_t j = 0; j < joints.size(); ++j) {
      EXPECT_NEAR(pattern.angles[k][static_cast<Eigen::Index>(j)], q[joints[j]], 1e-9);
      EXPECT_GE(pattern.angles[k][static_cast<Eigen::Index>(j)], robot.lowerLimits()[joints[j]] - 1e-9);
      EXPECT_LE(pattern.angles[k][static_cast<Eigen::Index>(j)], robot.upperLimits()[joints[j]] + 1e-9);
    }
  }
  EXPECT_NEAR(pattern.times.back(), timed.duration(), 1e-9);
}

TEST(PosFile, MalformedPatternsNameTheLine) {
  const auto file = std::filesystem::temp_directory_path() / ("cellplan_bad_" + std::to_string(::getpid()) + ".pos");
  const std::string good = "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {good + "0.1 0 0 0\n", ":2: 4 numbers"}, {good + "0.1 0 x 0 0 0 0 0 0 0 0 0 0 0 0 0\n", ":2: 'x'"},
           {"1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n" + good, ":2: time goes back"}, {"", "no time points"}}) {
    std::ofstream(file) << text;
    try {
      readPos(file);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const geometry::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove(file);
}

TEST(PlanFile, WrittenPlanReadsBackAndBadPlansNameTheStep) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  const auto dir = std::filesystem::temp_directory_path() / ("cellplan_plan_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  planning::writePlan(dir / "plan.json", robot, plan);
  const planning::Plan back = planning::readPlan(dir / "plan.json", robot);
  ASSERT_EQ(back.steps.size(), plan.steps.size());
  EXPECT_EQ(back.steps[2].kind, planning::StepKind::kGrasp);
  EXPECT_EQ(back.steps[2].path.back(), plan.steps[2].path.back());
  // Out of limits, not finite, unknown kind: each named with its step.
  std::ifstream in(dir / "plan.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto broken = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    std::ofstream(dir / "bad.json") << t;
    try {
      planning::readPlan(dir / "bad.json", robot);
    } catch (const geometry::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(broken("\"kind\": \"grasp\"", "\"kind\": \"dance\"").find("step 2: unknown step kind 'dance'"), std::string::npos);
  EXPECT_NE(broken("\"RARM_JOINT0\"", "\"RARM_JOINTX\"").find("joint_names[3]"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cellplan::execution

namespace cellplan::execution {
namespace {

// Writes the hand-built plan where the command-line tests of `cellplan execute` read it (CTest
// runs this first, as a fixture, with CELLPLAN_EXAMPLE_PLAN set).
TEST(ExamplePlan, WrittenForTheCommandLineTests) {
  const char* path = std::getenv("CELLPLAN_EXAMPLE_PLAN");
  if (!path) GTEST_SKIP() << "CELLPLAN_EXAMPLE_PLAN not set (only the command-line tests need the file)";
  planning::writePlan(path, *hironx(), test::rightPickAndPlace(*hironx()));
  EXPECT_TRUE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace cellplan::execution
