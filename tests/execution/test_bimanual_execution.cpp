// The two-hand tasks of datasets/tasks planned over 20 seeds each and executed on hironx-sim
// (with their cell, and following the plan's object in its hands: --plan): every plan found,
// checked and run to its end, and the hands' relative pose measured from the joint angles
// hironx-sim streams as it moves (every 10 ms of simulated time), by forward kinematics, while
// both hands hold the object. And hironx-sim's own check of that pose: a motion that strains
// the object is refused, or stops the robot.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <thread>

#include "execution/executor.h"
#include "execution/simulator_client.h"
#include "geometry/file_io.h"
#include "geometry/kinematics.h"
#include "planning/closed_chain.h"
#include "planning/plan.h"
#include "planning/task_planner.h"
#include "sim_process.h"
#include "sim_socket.h"
#include "test_support.h"

namespace cellplan::execution {
namespace {

// hironx-sim's speed-up: the plans' tens of seconds in a few. It follows the held object in steps
// of at most 10 ms of simulated time whatever the speed-up, so its chain check is not coarser.
const std::string kSimTimeScale = "30";

using planning::ChainError;

// The joint angles hironx-sim streams to a subscriber, collected on a thread of their own.
class JointStream {
 public:
  explicit JointStream(int port) : socket_(port) {
    socket_.send(R"({"jsonrpc": "2.0", "id": 1, "method": "subscribe", "params": {"period": 0.01}})"
                 "\n");
    reader_ = std::thread([this] {
      while (!stop_) {
        const nlohmann::json j = socket_.readJson(0.2);
        if (!j.is_object() || j.value("method", "") != "jointState") continue;
        const auto angles = j["params"]["angles"].get<std::vector<double>>();
        const std::lock_guard<std::mutex> lock(mutex_);
        states_.push_back(Eigen::Map<const Eigen::VectorXd>(angles.data(), static_cast<Eigen::Index>(angles.size())));
      }
    });
  }
  ~JointStream() {
    stop_ = true;
    reader_.join();
  }
  std::vector<Eigen::VectorXd> take() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return std::exchange(states_, {});
  }

 private:
  test::RawSocket socket_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<Eigen::VectorXd> states_;
  std::thread reader_;
};

// The worst strain of the chain over the streamed states in which both hands are closed as the
// plan's two-hand carries hold the object, against the relative pose each carry starts with.
ChainError chainOver(const geometry::RobotModel& robot, const planning::Plan& plan,
                     const std::vector<Eigen::VectorXd>& states, int& measured) {
  const geometry::Arm& a = robot.arms().front();
  const geometry::Arm& b = robot.arms().back();
  const int fa = robot.groups()[*a.hand].variables.front(), fb = robot.groups()[*b.hand].variables.front();
  geometry::KinematicsData kin(robot);
  std::vector<std::pair<Eigen::Vector2d, geometry::Pose>> carries;  // the fingers, the hands' relative pose
  for (const auto& step : plan.steps) {
    if (step.kind != planning::StepKind::kTransfer || step.arm != "both") continue;
    const Eigen::VectorXd& q = step.path.front();
    carries.emplace_back(Eigen::Vector2d(q[fa], q[fb]), planning::handsRelativePose(robot, kin, q, a, b));
  }
  ChainError worst;
  measured = 0;
  for (const Eigen::VectorXd& q : states) {
    for (const auto& [fingers, T] : carries) {
      if ((Eigen::Vector2d(q[fa], q[fb]) - fingers).cwiseAbs().maxCoeff() > 1e-9) continue;
      worst = worst.worst(planning::chainError(T, planning::handsRelativePose(robot, kin, q, a, b)));
      ++measured;
      break;
    }
  }
  return worst;
}

class TwoHandTaskOnTheSimulator : public ::testing::TestWithParam<std::string> {};

TEST_P(TwoHandTaskOnTheSimulator, TwentySeedsPlannedAndExecutedWithTheChainKept) {
  const planning::Task task = planning::readTask(test::datasetsDir() / "tasks" / (GetParam() + ".json"));
  const planning::TaskSetup setup = planning::setUpTask(task);
  const test::TempDir dir("two_hand_" + GetParam());
  ChainError worst;
  int executed = 0, measured = 0, bimanual = 0;
  // 20 seeds; CELLPLAN_TEST_SEEDS sets fewer for the sanitizer runs (scripts/sanitize.sh), whose
  // code is as much checked by two and which run each several times slower.
  const int seeds = std::getenv("CELLPLAN_TEST_SEEDS") ? std::atoi(std::getenv("CELLPLAN_TEST_SEEDS")) : 20;
  ASSERT_GT(seeds, 0) << "CELLPLAN_TEST_SEEDS must be a count";
  for (std::uint64_t seed = 1; seed <= std::uint64_t(seeds); ++seed) {
    planning::ManipulationOptions options = planning::manipulationOptions(task);
    options.seed = seed;
    planning::ManipulationResult result = planning::planManipulation(setup.problem, options);
    ASSERT_TRUE(result.found) << "seed " << seed << ": " << result.reason;
    planning::describeCell(setup, result.plan);
    // A fresh hironx-sim for each plan: the object where the plan takes it from.
    const std::filesystem::path plan_file = dir.path() / "plan.json";
    planning::writePlan(plan_file, *setup.robot, result.plan);
    test::SimProcess sim({"--time-scale", kSimTimeScale, "--scene", setup.scene.source.string(), "--robot",
                          task.robot.string(), "--plan", plan_file.string()});
    SimulatorClient client(*setup.robot, sim.address());
    JointStream stream(sim.port());
    const ExecutionResult r =
        executePlan(MotionChecker::forPlan(setup.robot, result.plan), result.plan, client, {}, {});
    ASSERT_TRUE(r.ok) << "seed " << seed << ": " << r.reason;
    executed += 1;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the last states streamed
    int n = 0;
    worst = worst.worst(chainOver(*setup.robot, result.plan, stream.take(), n));
    measured += n;
    bimanual += result.plan.style.rfind("bimanual", 0) == 0;
  }
  std::printf(
      "[ %s ] %d of %d seeds executed, %d two-hand plans; %d streamed states with both hands on it: the hands' "
      "relative pose strays at most %.4f mm, %.4f deg\n",
      GetParam().c_str(), executed, seeds, bimanual, measured, worst.position * 1e3, worst.angle * 180 / M_PI);
  EXPECT_EQ(executed, seeds);
  if (task.options.hands == planning::Hands::kBoth || setup.problem.hands.hands == planning::Hands::kBoth) {
    EXPECT_EQ(bimanual, seeds);
    EXPECT_GT(measured, 0);
  }
  EXPECT_TRUE(worst.within()) << worst.position << " m, " << worst.angle << " rad";
}

TEST(TwoHandCarry, AStepThatStrainsTheChainIsRefusedBeforeAnythingMoves) {
  const planning::Task task = planning::readTask(test::datasetsDir() / "tasks/task4_tray_to_shelf.json");
  const planning::TaskSetup setup = planning::setUpTask(task);
  planning::ManipulationResult result = planning::planManipulation(setup.problem, planning::manipulationOptions(task));
  ASSERT_TRUE(result.found) << result.reason;
  planning::describeCell(setup, result.plan);
  const MotionChecker checker = MotionChecker::forPlan(setup.robot, result.plan);
  const TimingLimits limits = timingLimits(*setup.robot);
  EXPECT_NO_THROW(checkPlan(checker, result.plan, limits, 0.05));
  // The carry with the left arm's wrist turned 0.02 rad more at its middle point: the left hand
  // moves about 2 mm against the right one, as two arms out of step would.
  std::size_t carry = 0;
  for (std::size_t i = 0; i < result.plan.steps.size(); ++i)
    if (result.plan.steps[i].kind == planning::StepKind::kTransfer && result.plan.steps[i].path.size() > 2) carry = i;
  ASSERT_GT(carry, 0u);
  auto& path = result.plan.steps[carry].path;
  path[path.size() / 2][setup.robot->groupNamed("larm").variables[4]] += 0.02;
  std::size_t failed = 0;
  try {
    checkPlan(checker, result.plan, limits, 0.05, 0, &failed);
    FAIL() << "accepted";
  } catch (const ControllerError& e) {
    EXPECT_EQ(failed, carry);
    EXPECT_NE(std::string(e.what()).find("both hands hold the object but their relative pose strays"),
              std::string::npos)
        << e.what();
  }
}

// hironx-sim with task4's plan, run up to the two-hand carry (both hands closed on the tray).
class StrainedObject : public ::testing::Test {
 protected:
  void SetUp() override {
    const planning::Task task = planning::readTask(test::datasetsDir() / "tasks/task4_tray_to_shelf.json");
    setup_.emplace(planning::setUpTask(task));
    planning::ManipulationResult result =
        planning::planManipulation(setup_->problem, planning::manipulationOptions(task));
    ASSERT_TRUE(result.found) << result.reason;
    planning::describeCell(*setup_, result.plan);
    planning::writePlan(dir_.path() / "plan.json", *setup_->robot, result.plan);
    std::size_t carry = 0;
    while (carry < result.plan.steps.size() &&
           !(result.plan.steps[carry].kind == planning::StepKind::kTransfer && result.plan.steps[carry].arm == "both"))
      ++carry;
    ASSERT_LT(carry, result.plan.steps.size()) << "task4's plan has no two-hand carry";
    result.plan.steps.resize(carry);
    sim_.emplace(std::vector<std::string>{"--time-scale", kSimTimeScale, "--robot", task.robot.string(), "--plan",
                                          (dir_.path() / "plan.json").string(), "--record", record().string()});
    client_.emplace(*setup_->robot, sim_->address());
    const ExecutionResult r =
        executePlan(MotionChecker::forPlan(setup_->robot, result.plan), result.plan, *client_, {}, {});
    ASSERT_TRUE(r.ok) << r.reason;
    q_ = client_->jointAngles();
  }
  std::filesystem::path record() const { return dir_.path() / "stops.jsonl"; }
  // The left wrist turned: the left hand moves against the right one, about 10 mm.
  Eigen::VectorXd leftWristTurned() const {
    const geometry::JointGroup& larm = setup_->robot->groupNamed("larm");
    Eigen::VectorXd values = geometry::groupValues(larm, q_);
    values[4] += 0.1;
    return values;
  }

  test::TempDir dir_{"strained_object"};
  std::optional<planning::TaskSetup> setup_;
  std::optional<test::SimProcess> sim_;
  std::optional<SimulatorClient> client_;
  Eigen::VectorXd q_;
};

TEST_F(StrainedObject, AMotionOfOneArmIsRefusedAndTheChestTurningBothIsNot) {
  try {
    client_->setJointAnglesOfGroup("larm", leftWristTurned(), 1.0);
    FAIL() << "hironx-sim took a motion of one arm while both hands hold the tray";
  } catch (const ControllerError& e) {
    EXPECT_EQ(e.code(), ControllerError::kCollision);
    EXPECT_NE(std::string(e.what()).find("strains the object"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("both hands hold tray_40x16 but their relative pose strays"),
              std::string::npos)
        << e.what();
  }
  // The chest carries both arms: the hands keep their relative pose.
  const geometry::JointGroup& torso = setup_->robot->groupNamed("torso");
  client_->setJointAnglesOfGroup("torso", geometry::groupValues(torso, q_).array() + 0.05, 1.0);
  client_->waitInterpolationOfGroup("torso");
  EXPECT_FALSE(client_->status().alarm);
  EXPECT_NEAR(geometry::groupValues(torso, client_->jointAngles())[0], geometry::groupValues(torso, q_)[0] + 0.05,
              1e-6);
}

TEST_F(StrainedObject, AMotionThatStrainsItUncheckedStopsTheRobotWithTheAlarm) {
  // A hand's motion queued (its fingers kept where they are): the hands' state through the next
  // command is not known when it is checked, so it is taken, and the motion itself is watched.
  const geometry::JointGroup& lhand = setup_->robot->groupNamed("lhand");
  client_->setHandWidth("lhand", 2.0 * q_[lhand.variables.front()], 3.0);
  client_->setJointAnglesOfGroup("larm", leftWristTurned(), 1.0);
  bool alarm = false;
  for (int i = 0; i < 300 && !alarm; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    alarm = client_->status().alarm;
  }
  ASSERT_TRUE(alarm) << "the strained tray did not stop the robot";
  // Stopped within a tick of the limit: the left hand moved little more than 1 mm against the right.
  geometry::KinematicsData kin(*setup_->robot);
  const geometry::Arm& a = setup_->robot->arms().front();
  const geometry::Arm& b = setup_->robot->arms().back();
  const ChainError e =
      planning::chainError(planning::handsRelativePose(*setup_->robot, kin, q_, a, b),
                           planning::handsRelativePose(*setup_->robot, kin, client_->jointAngles(), a, b));
  std::printf("[ hironx-sim ] stopped with the hands %.3f mm, %.3f deg out of their hold\n", e.position * 1e3,
              e.angle * 180 / M_PI);
  EXPECT_GT(e.position, planning::kChainPositionLimit);
  EXPECT_LT(e.position, 5 * planning::kChainPositionLimit);
  const std::string stops = geometry::readTextFile(record());
  EXPECT_NE(stops.find("\"cause\":\"object strained\""), std::string::npos) << stops;
  EXPECT_NE(stops.find("relative pose strays"), std::string::npos) << stops;
  EXPECT_THROW(
      client_->setJointAnglesOfGroup("larm", geometry::groupValues(setup_->robot->groupNamed("larm"), q_), 1.0),
      ControllerError);  // the alarm holds until servoOn
}

INSTANTIATE_TEST_SUITE_P(Tasks, TwoHandTaskOnTheSimulator,
                         ::testing::Values("task4_tray_to_shelf", "task5_heavy_box_across_table",
                                           "task6_bar_end_for_end"));

}  // namespace
}  // namespace cellplan::execution
