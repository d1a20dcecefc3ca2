#include <gtest/gtest.h>

#include <fstream>

#include "execution/dry_run_controller.h"
#include "execution/executor.h"
#include "execution/motion_check.h"
#include "execution/pos_file.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/kinematics.h"
#include "geometry/mesh_io.h"
#include "geometry/scene.h"
#include "test_meshes.h"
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
  const ExecutionResult r = executePlan(MotionChecker(hironx(), nullptr), plan, controller, {},
                                        jsonLog([&](const std::string& l) { log.push_back(l); }));
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.steps_done, plan.steps.size());
  ASSERT_EQ(log.size(), plan.steps.size() + 1);  // the check, then every step
  EXPECT_NE(log[0].find("\"check\":\"passed\""), std::string::npos) << log[0];
  EXPECT_LT((controller.jointAngles() - plan.steps.back().path.back()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(r.motion_time, 1.0);
  EXPECT_NE(log[3].find("\"kind\":\"grasp\""), std::string::npos) << log[3];
}

// The events are typed: the check first, then one StepDone per step in order, naming the step's
// kind as the plan does; the JSON log line of each is the same event's.
TEST(Executor, ReportsTheCheckThenEveryStepAsTypedEvents) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  DryRunController controller(robot, plan.steps.front().path.front());
  std::vector<ExecutionEvent> events;
  const ExecutionResult r = executePlan(MotionChecker(hironx(), nullptr), plan, controller, {},
                                        [&](const ExecutionEvent& e) { events.push_back(e); });
  ASSERT_TRUE(r.ok) << r.reason;
  ASSERT_EQ(events.size(), plan.steps.size() + 1);
  ASSERT_TRUE(std::holds_alternative<PlanChecked>(events[0]));
  EXPECT_EQ(std::get<PlanChecked>(events[0]).steps, plan.steps.size());
  double motion = 0;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    ASSERT_TRUE(std::holds_alternative<StepDone>(events[i + 1])) << i;
    const StepDone& done = std::get<StepDone>(events[i + 1]);
    EXPECT_EQ(done.step, i);
    EXPECT_EQ(done.kind, planning::toString(plan.steps[i].kind));
    EXPECT_EQ(done.arm, plan.steps[i].arm);
    EXPECT_FALSE(done.resumed);
    motion += done.duration_s;
    EXPECT_NE(jsonLine(done).find("\"status\":\"done\""), std::string::npos) << jsonLine(done);
  }
  EXPECT_DOUBLE_EQ(motion, r.motion_time);
}

TEST(Executor, LostControllerMidStepStopsBothArmsAndResumeFinishesThePlan) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  FailingController controller(robot, plan.steps.front().path.front(), 3);  // fails in the 4th moving step
  std::vector<std::string> log;
  const auto collect = [&](const std::string& l) { log.push_back(l); };
  const ExecutionResult failed = executePlan(MotionChecker(hironx(), nullptr), plan, controller, {}, jsonLog(collect));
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
  resume.resume = true;
  const ExecutionResult done =
      executePlan(MotionChecker(hironx(), nullptr), plan, controller, resume, jsonLog(collect));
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
  const ExecutionResult r = executePlan(MotionChecker(hironx(), nullptr), plan, controller, options, {});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("from step 5's path; it is on step 0's: resume from 0"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.stop_confirmed) << r.stop;
}

TEST(Executor, RobotOnNoStepOfThePlanIsSaidSo) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  Eigen::VectorXd elsewhere = plan.steps.front().path.front();
  elsewhere[robot.groupNamed("larm").variables[0]] += 0.5;  // the idle arm moved away by hand
  DryRunController controller(robot, elsewhere);
  ExecutionOptions options;
  options.resume_from = 4;
  const ExecutionResult r = executePlan(MotionChecker(hironx(), nullptr), plan, controller, options, {});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("on no step of the plan (nearest: step 0, 0.500"), std::string::npos) << r.reason;
  std::size_t nearest = 9;
  EXPECT_FALSE(stepAt(robot, plan, elsewhere, timingLimits(robot), 0.05, 0.05, &nearest).has_value());
  EXPECT_EQ(nearest, 0u);
  // Where one step ends the next begins: a robot there is on the next one.
  EXPECT_EQ(stepAt(robot, plan, plan.steps[3].path.back(), timingLimits(robot), 0.05, 0.05),
            std::optional<std::size_t>(4));
}

// A controller that raises a servo alarm at its second motion command, as hironx-sim's
// --alarm-after does; servoOn resets it once the operator has cleared the cause.
class AlarmController : public DryRunController {
 public:
  using DryRunController::DryRunController;
  void setJointAnglesSequenceOfGroup(const std::string& group, const std::vector<Eigen::VectorXd>& angles,
                                     const std::vector<double>& tms) override {
    if (alarm_ || ++commands_ == 2) {
      alarm_ = true;
      throw ControllerError(ControllerError::kServoAlarm, "servo alarm");
    }
    DryRunController::setJointAnglesSequenceOfGroup(group, angles, tms);
  }
  ControllerStatus status() override { return {DryRunController::status().servo_on, alarm_}; }
  void servoOn() override {
    alarm_ = false;
    ++servo_ons;
    DryRunController::servoOn();
  }
  int servo_ons = 0;

 private:
  bool alarm_ = false;
  int commands_ = 0;
};

TEST(Executor, ResumeAfterAServoAlarmSwitchesTheServosBackOnAndFinishes) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  AlarmController controller(robot, plan.steps.front().path.front());
  const MotionChecker checker(hironx(), nullptr);
  const ExecutionResult failed = executePlan(checker, plan, controller, {}, {});
  ASSERT_FALSE(failed.ok);
  EXPECT_NE(failed.reason.find("servo alarm"), std::string::npos);
  // Without asking to resume, an alarm is not reset behind the operator's back.
  ExecutionOptions again;
  again.resume_from = *failed.failed_step;
  const ExecutionResult refused = executePlan(checker, plan, controller, again, {});
  ASSERT_FALSE(refused.ok);
  EXPECT_NE(refused.reason.find("clear its cause, then resume"), std::string::npos) << refused.reason;
  EXPECT_EQ(controller.servo_ons, 0);
  std::vector<std::string> log;
  again.resume = true;
  const ExecutionResult done =
      executePlan(checker, plan, controller, again, jsonLog([&](const std::string& l) { log.push_back(l); }));
  ASSERT_TRUE(done.ok) << done.reason;
  EXPECT_EQ(controller.servo_ons, 1);
  EXPECT_NE(log.at(1).find("\"alarm_reset\":true,\"status\":\"servo on\""), std::string::npos) << log.at(1);
}

// A controller that is gone: every call fails, the stop too. What happened is not known.
class GoneController : public DryRunController {
 public:
  using DryRunController::DryRunController;
  void setJointAnglesSequenceOfGroup(const std::string&, const std::vector<Eigen::VectorXd>&,
                                     const std::vector<double>&) override {
    gone = true;
    throw ControllerError(ControllerError::kConnection, "connection lost");
  }
  void clearOfGroup(const std::string& group, double tm) override {
    if (gone) throw ControllerError(ControllerError::kConnection, "connection lost");
    DryRunController::clearOfGroup(group, tm);
  }
  bool gone = false;
};

// One that answers the stop but whose arms go on moving.
class DriftingController : public FailingController {
 public:
  using FailingController::FailingController;
  Eigen::VectorXd jointAngles() override {
    Eigen::VectorXd q = FailingController::jointAngles();
    q[hironx()->groupNamed("rarm").variables[0]] += 1e-3 * ++reads_;
    return q;
  }

 private:
  int reads_ = 0;
};

TEST(Executor, AStopIsClaimedOnlyWhenTheControllerAnsweredAndTheArmsAreStill) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  const MotionChecker checker(hironx(), nullptr);
  GoneController gone(robot, plan.steps.front().path.front());
  const ExecutionResult lost = executePlan(checker, plan, gone, {}, {});
  ASSERT_FALSE(lost.ok);
  EXPECT_FALSE(lost.stop_confirmed);
  EXPECT_NE(lost.stop.find("the stop was not answered"), std::string::npos) << lost.stop;

  DriftingController drifting(robot, plan.steps.front().path.front(), 1);
  const ExecutionResult moving = executePlan(checker, plan, drifting, {}, {});
  ASSERT_FALSE(moving.ok);
  EXPECT_FALSE(moving.stop_confirmed);
  EXPECT_NE(moving.stop.find("still moving"), std::string::npos) << moving.stop;

  FailingController answering(robot, plan.steps.front().path.front(), 1);
  const ExecutionResult stopped = executePlan(checker, plan, answering, {}, {});
  ASSERT_FALSE(stopped.ok);
  EXPECT_TRUE(stopped.stop_confirmed) << stopped.stop;
}

TEST(MotionChecker, SelfCollidingPlanIsRefusedBeforeAnythingMovesOrIsWritten) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::selfCollidingPlan(robot);
  const MotionChecker checker(hironx(), nullptr);
  DryRunController controller(robot, plan.steps.front().path.front());
  std::vector<std::string> log;
  const ExecutionResult r =
      executePlan(checker, plan, controller, {}, jsonLog([&](const std::string& l) { log.push_back(l); }));
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("CHEST_JOINT0_Link"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("RARM_JOINT1_Link"), std::string::npos) << r.reason;
  EXPECT_EQ(controller.jointAngles(), plan.steps.front().path.front());  // nothing moved
  EXPECT_NE(log.back().find("\"motion_sent\":false"), std::string::npos) << log.back();
  const auto dir = std::filesystem::temp_directory_path() / ("cellplan_pos_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  EXPECT_THROW(writePosFiles(dir, checker, plan, timingLimits(robot)), ControllerError);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  std::filesystem::remove_all(dir);
}

// The cell as a scene with one obstacle: a box standing where the hand-built plan picks.
// A crate, and the support surface the test plan's box stands on (its bottom at z = -0.24): where
// a release leaves it, held up.
geometry::Scene sceneWithBoxAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& size) {
  geometry::TriangleMesh box = test::boxMesh(size);
  for (auto& v : box.vertices) v += centre;
  geometry::Scene scene;
  scene.obstacles.push_back({"crate", "convex", "crate.obj", std::make_shared<const geometry::TriangleMesh>(box)});
  scene.support_surfaces.push_back(test::tableSurface(-0.24));
  return scene;
}

TEST(MotionChecker, ThePlanIsCheckedAgainstTheCellItWasMadeIn) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  const ExecutionOptions options;
  const TimingLimits limits = timingLimits(robot);
  // Clear of the cell (a crate far from the arms) it passes; with the crate where the hand
  // picks, step 1 (the approach) is refused, naming the crate.
  const geometry::Scene clear = sceneWithBoxAt({0.3, 0.6, -0.15}, {0.1, 0.1, 0.1});
  EXPECT_GT(checkPlan(MotionChecker(hironx(), &clear), plan, limits, options.sample_period), 100u);
  const geometry::Scene crate = sceneWithBoxAt({0.30, -0.25, -0.12}, {0.1, 0.1, 0.06});
  const MotionChecker checker(hironx(), &crate);
  EXPECT_TRUE(checker.checksCell());
  try {
    checkPlan(checker, plan, limits, options.sample_period);
    FAIL() << "a motion into the crate passed";
  } catch (const ControllerError& e) {
    EXPECT_EQ(e.code(), ControllerError::kCollision);
    EXPECT_NE(std::string(e.what()).find("crate"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("step ", 0), 0u) << e.what();
  }
}

TEST(MotionChecker, TheObjectInTheHandIsCheckedAgainstTheCellAndRestingAgainstTheRobot) {
  const auto& robot = *hironx();
  planning::Plan plan = test::rightPickAndPlace(robot);
  // The 5 x 5 x 10 cm box standing where the hand closes on it, 1 cm below its top.
  plan.object = planning::Plan::Object{test::datasetsDir() / "objects/box_5x5x10.obj", 1.0,
                                       geometry::Pose(Eigen::Translation3d(0.30, -0.25, -0.19))};
  const TimingLimits limits = timingLimits(robot);
  const geometry::Scene clear = sceneWithBoxAt({0.3, 0.6, -0.15}, {0.1, 0.1, 0.1});
  const MotionChecker checker(hironx(), &clear, &*plan.object);
  EXPECT_TRUE(checker.checksObject());
  EXPECT_GT(checkPlan(checker, plan, limits, 0.05), 100u);
  // A low wall across the carry, under the hand but in the way of the box it holds: the robot
  // alone clears it, the box does not.
  const geometry::Scene wall = sceneWithBoxAt({0.30, -0.175, -0.16}, {0.2, 0.01, 0.08});
  EXPECT_GT(checkPlan(MotionChecker(hironx(), &wall), plan, limits, 0.05), 100u);
  try {
    checkPlan(MotionChecker(hironx(), &wall, &*plan.object), plan, limits, 0.05);
    FAIL() << "the box was carried through the wall";
  } catch (const ControllerError& e) {
    EXPECT_NE(std::string(e.what()).find("step 4 (transfer)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("box_5x5x10"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("crate"), std::string::npos) << e.what();
  }
  // Resting where the hand passes on its way to the pick, the box is an obstacle to it.
  planning::Plan::Object in_the_way = *plan.object;
  in_the_way.initial = geometry::linkPose(robot, robot.armNamed("right").tcp, plan.steps[0].path[1]);
  try {
    checkPlan(MotionChecker(hironx(), &clear, &in_the_way), plan, limits, 0.05);
    FAIL() << "the hand went through the resting box";
  } catch (const ControllerError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("step 0 (transit): box_5x5x10 collides with R", 0), 0u) << e.what();
  }
}

TEST(MotionChecker, CornersCutBetweenTheSentPointsAreCheckedAndSpeedsAreTheSentOnes) {
  const auto& robot = *hironx();
  // A path that is within every limit as planned, timed so that one sent segment is too fast
  // for the controller: refused, naming the joint.
  Eigen::VectorXd a = robot.namedPose("initial"), b = a;
  b[robot.groupNamed("rarm").variables[0]] += 0.5;
  TimingOptions fast;
  fast.max_velocity = 100.0, fast.max_acceleration = 1000.0, fast.safety_factor = 1.0;
  TimingLimits limits = timingLimits(robot, fast);
  limits.velocity *= 10;  // a parameterisation that ignores the robot's limits
  const TimedPath timed = parameterize({a, b}, limits);
  try {
    MotionChecker(hironx(), nullptr).check(timed, 0.05);
    FAIL() << "a segment over the velocity limit passed";
  } catch (const ControllerError& e) {
    EXPECT_EQ(e.code(), ControllerError::kLimit);
    EXPECT_NE(std::string(e.what()).find("RARM_JOINT0 at"), std::string::npos) << e.what();
  }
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
  EXPECT_NE(broken("\"kind\": \"grasp\"", "\"kind\": \"dance\"").find("step 2: unknown step kind 'dance'"),
            std::string::npos);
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
  // Beside it, for the tests that every route refuses it: a plan into the robot's own chest,
  // and the cell of a crate where the example plan picks, as its scene.json and mesh.
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  planning::writePlan(folder / "self_colliding_plan.json", *hironx(), test::selfCollidingPlan(*hironx()));
  const geometry::Scene crate = sceneWithBoxAt({0.30, -0.25, -0.12}, {0.1, 0.1, 0.06});
  geometry::saveMesh(folder / "crate.obj", *crate.obstacles.front().mesh);
  geometry::writeFileAtomically(folder / "crate_scene.json", geometry::sceneJson(crate));
}

}  // namespace
}  // namespace cellplan::execution
