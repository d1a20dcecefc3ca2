// hironx-sim as a real subprocess on loopback, driven through the client and through raw sockets.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <thread>

#include "execution/executor.h"
#include "execution/simulator.h"
#include "execution/simulator_client.h"
#include "sim_process.h"
#include "sim_socket.h"
#include "test_plans.h"
#include "test_support.h"

namespace cellplan::execution {
namespace {

using nlohmann::json;
using test::hironx;
using test::RawSocket;
using test::SimProcess;

TEST(Simulator, PlanExecutesAndTheFinalJointStateMatches) {
  SimProcess sim({"--time-scale", "50"});
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  SimulatorClient client(robot, sim.address());
  const ExecutionResult r = executePlan(MotionChecker(hironx(), nullptr), plan, client, {}, {});
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_LT((client.jointAngles() - plan.steps.back().path.back()).cwiseAbs().maxCoeff(), 1e-9);
}

// Told of no plan, hironx-sim follows no object: getObjectPose is -32007 and the client says it
// cannot observe it (nullopt), never a pose of its own making.
TEST(Simulator, WithoutAPlanNoObjectIsObserved) {
  SimProcess sim({"--time-scale", "50"});
  SimulatorClient client(*hironx(), sim.address());
  EXPECT_FALSE(client.observedObject().has_value());
  try {
    client.call("getObjectPose", "{}");
    ADD_FAILURE() << "getObjectPose answered without an object";
  } catch (const ControllerError& e) {
    EXPECT_EQ(e.code(), ControllerError::kUnsupported) << e.what();
  }
}

TEST(Simulator, TrajectoryBreakingALimitIsRefusedBeforeAnythingMoves) {
  SimProcess sim({"--time-scale", "50"});
  const auto& robot = *hironx();
  SimulatorClient client(robot, sim.address());
  const Eigen::VectorXd before = client.jointAngles();
  const Eigen::VectorXd a = geometry::groupValues(robot.groupNamed("rarm"), before);
  Eigen::VectorXd b = a;
  b[0] += 1.0;  // 1 rad in 0.1 s
  try {
    client.setJointAnglesSequenceOfGroup("rarm", {a, b}, {1.0, 0.1});
    FAIL() << "accepted";
  } catch (const ControllerError& e) {
    EXPECT_EQ(e.code(), ControllerError::kLimit);
    EXPECT_NE(std::string(e.what()).find("RARM_JOINT0"), std::string::npos) << e.what();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(client.jointAngles(), before);
}

TEST(Simulator, MotionIntoTheCellIsRefusedWithTheCollidingPair) {
  // A cell with one block whose top is 6 cm below the right hand's initial TCP; the hand is sent 8 cm down.
  const auto dir = std::filesystem::temp_directory_path() / ("cellplan_sim_scene_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream obj(dir / "block.obj");
    for (int i = 0; i < 8; ++i) {
      obj << "v " << (i & 1 ? 0.38 : 0.28) << " " << (i & 2 ? -0.13 : -0.23) << " " << (i & 4 ? -0.06 : -0.16) << "\n";
    }
    for (const char* f :
         {"1 3 2", "2 3 4", "5 6 7", "6 8 7", "1 2 5", "2 6 5", "3 7 4", "4 7 8", "1 5 3", "3 5 7", "2 4 6", "4 8 6"}) {
      obj << "f " << f << "\n";
    }
    std::ofstream(dir / "scene.json") << R"({"format": "cellplan.scene", "version": 1, "support_surfaces": [],
      "obstacles": [{"id": "block", "mesh": "block.obj", "kind": "convex"}]})";
  }
  SimProcess sim({"--time-scale", "50", "--scene", (dir / "scene.json").string()});
  const auto& robot = *hironx();
  SimulatorClient client(robot, sim.address());
  const geometry::ArmIkSolver solver(robot, "right");
  geometry::Pose target = geometry::tcpPose(robot, solver.arm(), robot.defaultConfiguration());
  target.translation().z() -= 0.08;
  const auto r = solver.solve(target, {robot.defaultConfiguration()});
  ASSERT_TRUE(r.solved()) << r.reason;
  const Eigen::VectorXd down = geometry::groupValues(robot.groupNamed("rarm"), r.solutions.front());
  try {
    client.setJointAnglesOfGroup("rarm", down, 4.0);
    FAIL() << "accepted";
  } catch (const ControllerError& e) {
    EXPECT_EQ(e.code(), ControllerError::kCollision);
    EXPECT_NE(std::string(e.what()).find("block"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Simulator, DroppedConnectionIsReportedWithTheStepAndResumeFinishesThePlan) {
  SimProcess sim({"--time-scale", "50", "--drop-after", "3"});
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  std::optional<std::size_t> failed;
  {
    SimulatorClient client(robot, sim.address());
    const ExecutionResult r = executePlan(MotionChecker(hironx(), nullptr), plan, client, {}, {});
    ASSERT_FALSE(r.ok);
    failed = r.failed_step;
    EXPECT_NE(r.reason.find("connection lost"), std::string::npos) << r.reason;
    // The stop could not be sent on the lost connection: it is not claimed.
    EXPECT_FALSE(r.stop_confirmed) << r.stop;
    EXPECT_NE(r.stop.find("not answered"), std::string::npos) << r.stop;
  }
  ASSERT_TRUE(failed.has_value());
  // The same simulator, a new connection: it was dropped, not killed. Each connection gets 3
  // motion commands, so resume step by step until the plan is done.
  std::size_t from = *failed;
  for (int attempt = 0; attempt < 10 && from < plan.steps.size(); ++attempt) {
    SimulatorClient client(robot, sim.address());
    ExecutionOptions resume;
    resume.resume_from = from;
    resume.resume = true;
    const ExecutionResult r = executePlan(MotionChecker(hironx(), nullptr), plan, client, resume, {});
    if (r.ok) {
      from = plan.steps.size();
      EXPECT_LT((client.jointAngles() - plan.steps.back().path.back()).cwiseAbs().maxCoeff(), 1e-9);
    } else {
      ASSERT_TRUE(r.failed_step.has_value());
      ASSERT_GE(*r.failed_step, from) << r.reason;
      from = *r.failed_step;
    }
  }
  EXPECT_EQ(from, plan.steps.size());
}

TEST(Simulator, KilledServerIsReportedWithTheStep) {
  auto sim = std::make_unique<SimProcess>(std::vector<std::string>{"--time-scale", "1"});
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  SimulatorClient client(robot, sim->address(), 10.0);
  std::thread killer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(800));  // inside the 2.7 s first step
    sim->kill();
  });
  const ExecutionResult r = executePlan(MotionChecker(hironx(), nullptr), plan, client, {}, {});
  killer.join();
  EXPECT_FALSE(r.ok);
  ASSERT_TRUE(r.failed_step.has_value());
  EXPECT_EQ(*r.failed_step, 0u);
  EXPECT_NE(r.reason.find("connection lost"), std::string::npos) << r.reason;
}

// A step of 16,001 points (1.5 MB as one request, over hironx-sim's 1 MiB line) is sent as
// requests that fit, and runs to its end as one motion.
TEST(Simulator, AStepLongerThanOneRequestIsSplitAndRunsWhole) {
  SimProcess sim({"--time-scale", "200"});
  const auto& robot = *hironx();
  SimulatorClient client(robot, sim.address());
  const Eigen::VectorXd a = geometry::groupValues(robot.groupNamed("rarm"), client.jointAngles());
  std::vector<Eigen::VectorXd> angles;
  std::vector<double> tms;
  for (int k = 1; k <= 16001; ++k) {
    Eigen::VectorXd q = a;
    q[0] += 0.3 * std::sin(0.5 * std::numbers::pi * k / 16001.0);  // 0.3 rad out over 80 s
    angles.push_back(q);
    tms.push_back(0.005);
  }
  json points = json::array();
  for (const auto& q : angles) points.push_back(std::vector<double>(q.data(), q.data() + q.size()));
  ASSERT_GT(json({{"group", "rarm"}, {"angles", points}, {"tms", tms}}).dump().size(), kMaxRequestBytes);
  client.setJointAnglesSequenceOfGroup("rarm", angles, tms);
  client.waitInterpolationOfGroup("rarm");
  EXPECT_LT(
      (geometry::groupValues(robot.groupNamed("rarm"), client.jointAngles()) - angles.back()).cwiseAbs().maxCoeff(),
      1e-9);
}

// An answer without an id (a request hironx-sim could not read) ends the call at once, with the
// controller's reason, instead of waiting for an answer that never comes.
TEST(Simulator, AnErrorWithoutAnIdEndsTheCallAtOnce) {
  SimProcess sim({"--time-scale", "50"});
  SimulatorClient client(*hironx(), sim.address(), 120.0);
  const auto start = std::chrono::steady_clock::now();
  try {
    client.call("setJointAnglesOfGroup", json{{"pad", std::string(2 << 20, 'x')}}.dump());
    FAIL() << "an unreadable request was answered";
  } catch (const ControllerError& e) {
    EXPECT_NE(std::string(e.what()).find("could not read the setJointAnglesOfGroup request: request longer than 1 MiB"),
              std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

TEST(Simulator, SecondClientCannotTakeControlWhileOneHoldsIt) {
  SimProcess sim({"--time-scale", "50"});
  const auto& robot = *hironx();
  SimulatorClient first(robot, sim.address()), second(robot, sim.address());
  first.servoOn();  // takes control
  try {
    second.servoOff();
    FAIL() << "a second client commanded the robot";
  } catch (const ControllerError& e) {
    EXPECT_EQ(e.code(), ControllerError::kBusy);
  }
  EXPECT_EQ(second.jointAngles().size(), robot.variableCount());  // it may still watch
  first.call("releaseControl", "{}");
  EXPECT_NO_THROW(second.servoOn());
}

TEST(Simulator, MalformedTruncatedAndOversizedRequestsGetErrorsAndServingGoesOn) {
  SimProcess sim({});
  RawSocket s(sim.port());
  s.send("{this is not json\n");
  EXPECT_EQ(s.readJson()["error"]["code"], -32700);
  s.send("{\"jsonrpc\": \"2.0\", \"id\": 1}\n");
  EXPECT_EQ(s.readJson()["error"]["code"], -32600);
  s.send("{\"jsonrpc\": \"2.0\", \"id\": 2, \"method\": \"getJointAng\n");  // truncated
  EXPECT_EQ(s.readJson()["error"]["code"], -32700);
  s.send("{\"jsonrpc\": \"2.0\", \"id\": 3, \"method\": \"dance\"}\n");
  EXPECT_EQ(s.readJson()["error"]["code"], -32601);
  s.send(
      "{\"jsonrpc\": \"2.0\", \"id\": 4, \"method\": \"setJointAnglesOfGroup\", \"params\": {\"group\": \"rarm\"}}\n");
  EXPECT_EQ(s.readJson()["error"]["code"], -32602);
  s.send(std::string(2 << 20, 'x') + "\n");  // 2 MiB
  EXPECT_EQ(s.readJson()["error"]["code"], -32600);
  s.send("{\"jsonrpc\": \"2.0\", \"id\": 5, \"method\": \"getJointAngles\"}\n");
  const json ok = s.readJson();
  EXPECT_EQ(ok["id"], 5);
  EXPECT_EQ(ok["result"]["angles"].size(), static_cast<std::size_t>(hironx()->variableCount()));
}

TEST(Simulator, JointStatesStreamToASubscriber) {
  SimProcess sim({"--time-scale", "10"});
  RawSocket s(sim.port());
  s.send("{\"jsonrpc\": \"2.0\", \"id\": 1, \"method\": \"subscribe\", \"params\": {\"period\": 0.05}}\n");
  EXPECT_EQ(s.readJson()["result"], true);
  int states = 0;
  for (int i = 0; i < 5; ++i) states += s.readJson().value("method", "") == "jointState";
  EXPECT_EQ(states, 5);
}

}  // namespace
}  // namespace cellplan::execution
