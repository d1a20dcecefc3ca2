// End to end through ROS, as a real cell runs: a master of the test's own, hironx-sim --ros (the
// action servers, /joint_states, its limit and collision checks) and `cellplan execute --ros` of
// the plan of a default task (task 1), all separate processes. What is measured comes from
// /joint_states, as an operator's tools would see it:
// - at each step's end the robot is where the plan says, within 0.01 rad (1 mm for a finger);
// - a Stop (a cancel of every group's goals, sent by this test as another ROS client would) halts
//   every joint within 100 ms: the positions are constant from then on;
// - `execute --resume-from auto` completes the plan from where the robot stopped;
// - a motion only the controller sees colliding (its cell has a crate the plan does not know) is
//   a fault: exit 1 with the reason, the crate named.
// Figures are printed. Skipped with a message when rosmaster is not installed.

#include <actionlib_msgs/GoalID.h>
#include <gtest/gtest.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>

#include "execution/ros_controller.h"
#include "geometry/file_io.h"
#include "geometry/kinematics.h"
#include "geometry/mesh_io.h"
#include "geometry/scene.h"
#include "geometry/shape.h"
#include "planning/plan.h"
#include "ros_test_support.h"
#include "test_support.h"

namespace cellplan::test {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kTimeScale = 2.0;          // hironx-sim's speed-up: the plan's 15.6 s of motion in about 8 s
constexpr double kStepEndTolerance = 0.01;  // rad, what the issue asks
constexpr double kFingerTolerance = 0.001;  // m: a finger's 0.01 would be a fifth of its travel
constexpr double kStillTolerance = 1e-9;    // rad: "constant"; the simulator holds a stopped joint exactly

struct Sample {
  Clock::time_point received;
  Eigen::VectorXd q, velocity;
};

// Every /joint_states message, in the robot's variable order, with the time it came.
class JointStateRecorder {
 public:
  JointStateRecorder(ros::NodeHandle& node, const geometry::RobotModel& robot) : robot_(robot) {
    sub_ = node.subscribe("/joint_states", 1000, &JointStateRecorder::on, this, ros::TransportHints().tcpNoDelay());
  }
  std::vector<Sample> samples() {
    std::lock_guard lock(mutex_);
    return samples_;
  }

 private:
  void on(const sensor_msgs::JointState& m) {
    Sample s{Clock::now(), Eigen::VectorXd::Zero(robot_.variableCount()),
             Eigen::VectorXd::Zero(robot_.variableCount())};
    for (std::size_t j = 0; j < m.name.size(); ++j)
      for (int v = 0; v < robot_.variableCount(); ++v)
        if (robot_.variableName(v) == m.name[j])
          s.q[v] = m.position[j], s.velocity[v] = j < m.velocity.size() ? m.velocity[j] : 0.0;
    std::lock_guard lock(mutex_);
    samples_.push_back(std::move(s));
  }
  const geometry::RobotModel& robot_;
  ros::Subscriber sub_;
  std::mutex mutex_;
  std::vector<Sample> samples_;
};

// The largest difference between two configurations, fingers scaled so that their tolerance
// weighs as the joints' (1 mm as 0.01 rad).
double distance(const geometry::RobotModel& robot, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double d = 0.0;
  for (int v = 0; v < robot.variableCount(); ++v) {
    const bool finger = robot.joint(robot.variableJoint(v)).type == geometry::JointType::kPrismatic;
    d = std::max(d, std::abs(a[v] - b[v]) * (finger ? kStepEndTolerance / kFingerTolerance : 1.0));
  }
  return d;
}

// The fastest arm joint's speed, from the message's velocities.
double armSpeed(const geometry::RobotModel& robot, const Sample& s) {
  double fastest = 0.0;
  for (const char* arm : {"rarm", "larm"})
    for (int v : robot.groupNamed(arm).variables) fastest = std::max(fastest, std::abs(s.velocity[v]));
  return fastest;
}

class RosExecution : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = outputDir() / "ros_execution";
    fs::remove_all(folder_);
    fs::create_directories(folder_);
    master_ = std::make_unique<RosMaster>(folder_ / "rosmaster.log");
    if (!master_->available()) return;
    ros::M_string remappings;
    ros::init(remappings, "test_ros_execution", ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
    node_ = std::make_unique<ros::NodeHandle>();
    node_->setCallbackQueue(&queue_);
    spinner_ = std::make_unique<ros::AsyncSpinner>(1, &queue_);
    spinner_->start();
    // The plan of task 1 (the right arm takes the box out of the cage onto the table).
    const auto [code, out] =
        run({cellplanProgram(), "plan", (datasetsDir() / "tasks/task1_right_cage_to_table.json").string(), "-o",
             (folder_ / "plan.json").string()},
            folder_ / "plan.log", 300);
    ASSERT_EQ(code, 0) << out;
  }
  static void TearDownTestSuite() {
    if (spinner_) spinner_->stop();
    node_.reset();
    if (ros::isStarted()) ros::shutdown();
    master_.reset();
  }
  void SetUp() override {
    if (!master_->available()) GTEST_SKIP() << master_->why();
  }

  // hironx-sim --ros, ready once it says it serves.
  static std::unique_ptr<Child> startSimulator(const std::string& name, const std::vector<std::string>& extra) {
    std::vector<std::string> argv{simulatorProgram(), "--ros", "--time-scale", std::to_string(kTimeScale)};
    argv.insert(argv.end(), extra.begin(), extra.end());
    auto sim = std::make_unique<Child>(argv, folder_ / (name + ".log"));
    for (int i = 0; i < 500 && sim->output().find("serving ROS") == std::string::npos; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (sim->output().find("serving ROS") == std::string::npos)
      throw std::runtime_error("hironx-sim --ros: " + sim->output());
    return sim;
  }

  // `cellplan execute` of task 1's plan on the ROS interface, once an arm is seen moving at
  // 0.1 rad/s or more (null, with a failure, when none does within 30 s).
  static std::unique_ptr<Child> executeUntilTheArmMoves(const std::string& name) {
    JointStateRecorder recorder(*node_, *hironx());
    auto execute = std::make_unique<Child>(
        std::vector<std::string>{cellplanProgram(), "execute", (folder_ / "plan.json").string(), "--ros"},
        folder_ / (name + ".log"));
    const auto started = Clock::now();
    while (recorder.samples().empty() || armSpeed(*hironx(), recorder.samples().back()) < 0.1) {
      if (Clock::now() - started > std::chrono::seconds(30)) {
        ADD_FAILURE() << "no arm moved: " << execute->output();
        return nullptr;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return execute;
  }

  static inline fs::path folder_;
  static inline std::unique_ptr<RosMaster> master_;
  static inline ros::CallbackQueue queue_;
  static inline std::unique_ptr<ros::NodeHandle> node_;
  static inline std::unique_ptr<ros::AsyncSpinner> spinner_;
};

TEST_F(RosExecution, ATasksPlanRunsStopsWithinAHundredMillisecondsAndResumes) {
  const auto& robot = *hironx();
  const planning::Plan plan = planning::readPlan(folder_ / "plan.json", robot);
  const auto sim = startSimulator("sim_plan", {"--scene", plan.scene.string()});
  JointStateRecorder recorder(*node_, robot);
  // The stop as any ROS client sends it: a cancel of every goal, on every group's server.
  std::vector<ros::Publisher> cancels;
  for (const auto& [group, action] : execution::RosControllerOptions().actions) {
    cancels.push_back(node_->advertise<actionlib_msgs::GoalID>(action + "/cancel", 1));
    for (int i = 0; i < 300 && cancels.back().getNumSubscribers() == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_GT(cancels.back().getNumSubscribers(), 0u) << action;
  }

  Child first({cellplanProgram(), "execute", (folder_ / "plan.json").string(), "--ros"}, folder_ / "execute_first.log");
  // Stopped in the middle of an arm's motion: 2 s in, once an arm joint moves faster than 0.1 rad/s.
  const auto started = Clock::now();
  Clock::time_point cancelled;
  for (;;) {
    ASSERT_LT(Clock::now() - started, std::chrono::seconds(30)) << "the arms never moved: " << first.output();
    const auto samples = recorder.samples();
    if (Clock::now() - started > std::chrono::seconds(2) && !samples.empty() && armSpeed(robot, samples.back()) > 0.1) {
      cancelled = Clock::now();
      for (auto& c : cancels) c.publish(actionlib_msgs::GoalID());
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(first.wait(60), 1) << first.output();
  EXPECT_NE(first.output().find("execution stopped at step"), std::string::npos) << first.output();
  EXPECT_NE(first.output().find("(stopped)"), std::string::npos) << first.output();

  // The halt, from /joint_states: the first message from which every joint stays where it is.
  const auto samples = recorder.samples();
  std::size_t still = samples.size();
  for (std::size_t i = samples.size(); i-- > 0 && samples[i].received > cancelled;) {
    if ((samples[i].q - samples.back().q).cwiseAbs().maxCoeff() > kStillTolerance) break;
    still = i;
  }
  ASSERT_LT(still, samples.size()) << "no joint state after the cancel";
  const double halt_ms = std::chrono::duration<double, std::milli>(samples[still].received - cancelled).count();
  const double moved_after = still > 0 ? (samples[still].q - samples[still - 1].q).cwiseAbs().maxCoeff() : 0.0;
  std::cout << std::fixed << std::setprecision(1) << "stop: every joint constant " << halt_ms
            << " ms after the cancel (the /joint_states message of that moment; messages every 10 ms), held for "
            << std::chrono::duration<double, std::milli>(samples.back().received - samples[still].received).count()
            << " ms; last step " << std::setprecision(5) << moved_after << " rad\n";
  EXPECT_LT(halt_ms, 100.0);

  const auto [code, resumed] =
      run({cellplanProgram(), "execute", (folder_ / "plan.json").string(), "--ros", "--resume-from", "auto"},
          folder_ / "execute_resume.log", 120);
  EXPECT_EQ(code, 0) << resumed;
  EXPECT_NE(resumed.find("plan done"), std::string::npos) << resumed;

  // Every step's end, in order, on /joint_states within 0.01 rad.
  const auto all = recorder.samples();
  std::size_t from = 0;
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    // The first approach within the tolerance, followed to its closest (the robot rests there).
    double best = std::numeric_limits<double>::infinity();
    std::size_t at = all.size();
    for (std::size_t i = from; i < all.size(); ++i) {
      const double d = distance(robot, all[i].q, plan.steps[k].path.back());
      if (best <= kStepEndTolerance && d > best) break;
      if (d < best) best = d, at = i;
    }
    std::cout << "step " << k << " (" << planning::toString(plan.steps[k].kind) << "): end reached within "
              << std::setprecision(6) << best << " rad\n";
    ASSERT_LE(best, kStepEndTolerance) << "step " << k;
    from = at;
  }
}

// A crate where the right hand goes, known to the controller's cell only: the plan passes the
// command's own check, the controller aborts the goal, the command reports the fault.
TEST_F(RosExecution, AMotionIntoACollisionOnlyTheControllerSeesIsAFaultWithTheReason) {
  const auto& robot = *hironx();
  const planning::Plan plan = planning::readPlan(folder_ / "plan.json", robot);
  const Eigen::Vector3d hand =
      geometry::linkPose(robot, robot.armNamed("right").tcp, plan.steps[0].path.back()).translation();
  geometry::TriangleMesh box;
  geometry::appendBox(
      box, Eigen::AlignedBox3d(hand - Eigen::Vector3d::Constant(0.03), hand + Eigen::Vector3d::Constant(0.03)));
  geometry::Scene crate;
  crate.obstacles.push_back({"crate", "convex", "crate.obj", std::make_shared<const geometry::TriangleMesh>(box)});
  geometry::saveMesh(folder_ / "crate.obj", box);
  geometry::writeFileAtomically(folder_ / "crate_scene.json", geometry::sceneJson(crate));
  const auto sim = startSimulator("sim_crate", {"--scene", (folder_ / "crate_scene.json").string()});

  const auto [code, out] = run({cellplanProgram(), "execute", (folder_ / "plan.json").string(), "--ros"},
                               folder_ / "execute_crate.log", 120);
  std::cout << "fault: exit " << code << "\n"
            << out.substr(out.find("execution stopped") == std::string::npos ? 0 : out.find("execution stopped"));
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("execution stopped at step 0"), std::string::npos) << out;
  EXPECT_NE(out.find("collides"), std::string::npos) << out;
  EXPECT_NE(out.find("crate"), std::string::npos) << out;
  EXPECT_EQ(out.find("STOP NOT CONFIRMED"), std::string::npos) << out;  // the arm and its opening hand both stopped
}

// The controller lost mid-motion (killed): a connection error, and no stop claimed that was not seen.
TEST_F(RosExecution, AControllerLostMidMotionIsAConnectionFaultAndNoStopIsClaimed) {
  auto sim = startSimulator("sim_lost", {});
  auto execute = executeUntilTheArmMoves("execute_lost");
  ASSERT_TRUE(execute);
  sim.reset();  // SIGKILL
  const auto lost = Clock::now();
  EXPECT_EQ(execute->wait(60), 1) << execute->output();
  const std::string out = execute->output();
  std::cout << "lost controller: execute ended " << std::setprecision(2)
            << std::chrono::duration<double>(Clock::now() - lost).count() << " s after the kill\n"
            << out.substr(out.find("execution stopped") == std::string::npos ? 0 : out.find("execution stopped"));
  EXPECT_NE(out.find("went away"), std::string::npos) << out;
  EXPECT_NE(out.find("STOP NOT CONFIRMED"), std::string::npos) << out;
}

// The controller frozen mid-motion (SIGSTOP): its joint states stop, and that is the fault half a
// second later, not when the trajectory's result is overdue (10 s after its planned end); the
// stop after it is not claimed, as the arms cannot be seen.
TEST_F(RosExecution, AFrozenControllerIsAFaultWithinHalfASecond) {
  auto sim = startSimulator("sim_frozen", {});
  auto execute = executeUntilTheArmMoves("execute_frozen");
  ASSERT_TRUE(execute);
  sim->signal(SIGSTOP);
  const auto frozen = Clock::now();
  EXPECT_EQ(execute->wait(30), 1) << execute->output();
  const double after = std::chrono::duration<double>(Clock::now() - frozen).count();
  sim->signal(SIGCONT);
  const std::string out = execute->output();
  std::cout << "frozen controller: execute ended " << std::setprecision(2) << after << " s after SIGSTOP\n";
  EXPECT_NE(out.find("no /joint_states message for 0.5"), std::string::npos) << out;
  EXPECT_NE(out.find("not heard from"), std::string::npos) << out;
  EXPECT_NE(out.find("STOP NOT CONFIRMED"), std::string::npos) << out;  // a frozen controller's arms are not seen
  EXPECT_LT(after, 6.0) << out;  // the fault, then the stop's own look at the arms, then the exit  // 0.5 s of silence,
                                 // then the stop and the process exit
}

// `cellplan run --controller ros`: the whole job (perceive, plan, execute) onto the ROS interface.
TEST_F(RosExecution, RunExecutesTheWholeJobOnTheRosInterface) {
  const auto sim = startSimulator("sim_run", {});
  const auto [code, out] =
      run({cellplanProgram(), "run", "--controller", "ros", "--out", (folder_ / "run").string(), "--force"},
          folder_ / "run.log", 600);
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("'s plan on the cell's ROS interface"), std::string::npos) << out;
  // The ROS interface does not observe the object: the outcome is not measured, and said so.
  EXPECT_NE(out.find("placement not measured: the cell's ROS interface does not observe the object"), std::string::npos)
      << out;
  EXPECT_NE(geometry::readTextFile(folder_ / "run/summary.json").find("\"placement_measured_by\":\"not measured\""),
            std::string::npos);
}

// No master: the controller says so (kConnection), and execute exits 1 naming it.
// One FollowJointTrajectory goal per group, each started as it arrives: a two-hand carry cannot
// keep its closed chain there, and is refused before anything moves (hironx-sim --ros --plan
// would refuse each arm's goal alone; the executor says why first, and what to use instead).
TEST_F(RosExecution, ATwoHandPlanIsRefusedBeforeAnythingMoves) {
  const fs::path plan = folder_ / "two_hand.plan.json";
  const auto [planned, plan_out] =
      run({cellplanProgram(), "plan", (datasetsDir() / "tasks/task4_tray_to_shelf.json").string(), "-o", plan.string()},
          folder_ / "two_hand_plan.log", 300);
  ASSERT_EQ(planned, 0) << plan_out;
  const auto sim = startSimulator("sim_two_hand", {"--plan", plan.string()});
  JointStateRecorder recorder(*node_, *hironx());
  const auto [code, out] = run({cellplanProgram(), "execute", plan.string(), "--ros"}, folder_ / "two_hand.log", 120);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("moves the arms while both hands hold the object, and this controller starts each group's "
                     "motion on its own"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("--export-pos"), std::string::npos) << out;
  EXPECT_NE(out.find("nothing was sent to the robot"), std::string::npos) << out;
  const auto samples = recorder.samples();
  ASSERT_FALSE(samples.empty());
  EXPECT_LT((samples.back().q - samples.front().q).cwiseAbs().maxCoeff(), 1e-9) << "the robot moved";
  EXPECT_EQ(sim->output().find("takes hold"), std::string::npos) << sim->output();
}

TEST_F(RosExecution, NoMasterIsAConnectionError) {
  const std::string saved = std::getenv("ROS_MASTER_URI");
  const std::string nowhere = "http://127.0.0.1:" + std::to_string(freeLoopbackPort());
  ::setenv("ROS_MASTER_URI", nowhere.c_str(), 1);
  const auto [code, out] = run({cellplanProgram(), "execute", (folder_ / "plan.json").string(), "--ros"},
                               folder_ / "execute_nomaster.log", 60);
  ::setenv("ROS_MASTER_URI", saved.c_str(), 1);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("no ROS master answers at " + nowhere), std::string::npos) << out;
}

}  // namespace
}  // namespace cellplan::test
