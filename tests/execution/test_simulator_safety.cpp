// hironx-sim as a safety function (issue 13): no client can block another or the motion, stop
// always gets through, a lost controller stops the arms, and no request can bring it down.
// Deadlines here (100 ms to stop, 1 s to exit) are the behaviour under test, not speed targets.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "sim_process.h"
#include "sim_socket.h"
#include "test_support.h"

namespace cellplan::execution {
namespace {

using nlohmann::json;
using test::hironx;
using test::RawSocket;
using test::readStops;
using test::SimProcess;
using test::wallMs;
using Clock = std::chrono::steady_clock;

// A --record file of this test program's own, empty.
std::string recordFile(const std::string& name) {
  const auto path =
      std::filesystem::temp_directory_path() / ("cellplan_sim_" + std::to_string(::getpid()) + "_" + name + ".jsonl");
  std::filesystem::remove(path);
  return path.string();
}

std::vector<double> groupAngles(const json& angles, const char* group) {
  return test::groupAngles(*hironx(), angles, group);
}
json rarmMoved(double delta) { return test::movedFromDefault(*hironx(), "rarm", delta); }

json angles(RawSocket& s) { return s.call("getJointAngles").at("result").at("angles"); }

const json* lastStop(const std::vector<json>& stops, const std::string& cause) {
  for (auto it = stops.rbegin(); it != stops.rend(); ++it) {
    if (it->value("cause", "") == cause) return &*it;
  }
  return nullptr;
}

// The record's stop of `cause`, waited for up to a second (the record is written as it happens).
json awaitStop(const std::string& record, const std::string& cause) {
  for (int i = 0; i < 100; ++i) {
    const auto stops = readStops(record);
    if (const json* s = lastStop(stops, cause)) return *s;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return json();
}

// The arms hold still: two readings 200 ms apart agree.
void expectStill(RawSocket& s) {
  const json a = angles(s);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(angles(s), a);
}

TEST(SimulatorSafety, ControllerThatDisconnectsMidWaitStopsTheArmsAndLeavesTheSimulatorServing) {
  const std::string record = recordFile("mid_wait");
  SimProcess sim({"--record", record});
  std::int64_t closed_ms = 0;
  {
    RawSocket a(sim.port());
    ASSERT_EQ(a.call("subscribe", {{"period", 0.05}})["result"], true);
    ASSERT_EQ(a.call("setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", rarmMoved(0.5)}, {"tm", 10.0}})["result"],
              true);
    a.send(R"({"jsonrpc": "2.0", "id": 99, "method": "waitInterpolationOfGroup", "params": {"group": "rarm"}})"
           "\n");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    closed_ms = wallMs();
  }
  RawSocket b(sim.port());
  const auto t0 = Clock::now();
  EXPECT_FALSE(b.call("getJointAngles", json::object(), 1.0).is_discarded()) << "no answer after the client went";
  EXPECT_LT(Clock::now() - t0, std::chrono::milliseconds(100));
  const json stop = awaitStop(record, "controller disconnected");
  ASSERT_FALSE(stop.is_null()) << "no stop recorded";
  EXPECT_TRUE(stop["moving"].get<bool>());
  EXPECT_LT(stop["wall_ms"].get<std::int64_t>() - closed_ms, 100) << stop.dump();
  expectStill(b);
  EXPECT_EQ(b.call("emergencyStop", json::object(), 1.0)["result"], true);
  EXPECT_TRUE(sim.terminate(1.0)) << "SIGTERM did not end it within 1 s";
}

TEST(SimulatorSafety, KilledControllerStopsTheArmsWithin100Ms) {
  const std::string record = recordFile("killed");
  SimProcess sim({"--record", record});
  RawSocket watch(sim.port());
  std::int64_t killed_ms = 0;
  {
    RawSocket a(sim.port());
    ASSERT_EQ(a.call("setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", rarmMoved(0.5)}, {"tm", 10.0}})["result"],
              true);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    killed_ms = wallMs();
    a.reset();
  }
  const json stop = awaitStop(record, "controller disconnected");
  ASSERT_FALSE(stop.is_null()) << "no stop recorded";
  EXPECT_TRUE(stop["moving"].get<bool>());
  EXPECT_LT(stop["wall_ms"].get<std::int64_t>() - killed_ms, 100) << stop.dump();
  expectStill(watch);
  // Control was released with it: another client may command the robot.
  EXPECT_EQ(watch.call("servoOn")["result"], true);
}

TEST(SimulatorSafety, DropAfterFaultClosesTheControllerAndStopsTheArms) {
  const std::string record = recordFile("drop_after");
  SimProcess sim({"--record", record, "--drop-after", "1"});
  RawSocket watch(sim.port());
  RawSocket a(sim.port());
  ASSERT_EQ(a.call("setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", rarmMoved(0.5)}, {"tm", 10.0}})["result"],
            true);
  const auto sent_ms = wallMs();
  EXPECT_TRUE(
      a.call("setJointAnglesOfGroup", {{"group", "larm"}, {"angles", groupAngles(angles(watch), "larm")}, {"tm", 1.0}})
          .is_discarded());
  EXPECT_TRUE(a.closedByServer(1.0));
  const json stop = awaitStop(record, "dropped");
  ASSERT_FALSE(stop.is_null()) << "no stop recorded";
  EXPECT_TRUE(stop["moving"].get<bool>());
  EXPECT_LT(stop["wall_ms"].get<std::int64_t>() - sent_ms, 100) << stop.dump();
  expectStill(watch);
}

TEST(SimulatorSafety, AStopSentAsTheLastWordsOfAClientIsServed) {
  const std::string record = recordFile("last_words");
  SimProcess sim({"--record", record});
  RawSocket ctl(sim.port());
  ASSERT_EQ(ctl.call("setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", rarmMoved(0.5)}, {"tm", 10.0}})["result"],
            true);
  {
    RawSocket once(sim.port());
    once.send(R"({"jsonrpc": "2.0", "id": 1, "method": "emergencyStop"})");  // no newline: the close ends it
  }
  const json stop = awaitStop(record, "emergencyStop");
  ASSERT_FALSE(stop.is_null()) << "the stop was lost with its connection";
  EXPECT_TRUE(stop["moving"].get<bool>());
  expectStill(ctl);
}

// A long sequence takes many ms to check for collisions; meanwhile the robot moves on and a stop
// is answered at once, and the command checked meanwhile is not queued after the stop.
TEST(SimulatorSafety, ALongCollisionCheckHoldsUpNeitherTheStopNorTheMotion) {
  SimProcess sim({});
  RawSocket ctl(sim.port()), stopper(sim.port());
  ASSERT_EQ(ctl.call("setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", rarmMoved(0.2)}, {"tm", 10.0}})["result"],
            true);
  json points = json::array(), tms = json::array();
  for (int k = 0; k < 3000; ++k) points.push_back(rarmMoved(k % 2 ? 0.2 : 0.6)), tms.push_back(0.5);
  ctl.send(json{{"jsonrpc", "2.0"},
                {"id", 7},
                {"method", "setJointAnglesSequenceOfGroup"},
                {"params", {{"group", "rarm"}, {"angles", points}, {"tms", tms}}}}
               .dump() +
           "\n");
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const double sim0 = stopper.call("getJointAngles")["result"]["time"].get<double>();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double sim1 = stopper.call("getJointAngles")["result"]["time"].get<double>();
  EXPECT_GT(sim1 - sim0, 0.15) << "the motion stalled behind the check";
  const auto t0 = Clock::now();
  EXPECT_EQ(stopper.call("emergencyStop", json::object(), 1.0)["result"], true);
  EXPECT_LT(Clock::now() - t0, std::chrono::milliseconds(100));
  const json answer = ctl.readJson(0.01);
  ASSERT_TRUE(answer.is_discarded()) << "the check was over before the stop, the test proves nothing: "
                                     << answer.dump();
  const json late = ctl.readJson(30.0);
  EXPECT_TRUE(late.contains("error")) << "queued after the stop: " << late.dump();
  expectStill(stopper);
}

TEST(SimulatorSafety, ControllerThatMissesItsHeartbeatIsStoppedAndLosesControl) {
  const std::string record = recordFile("watchdog");
  SimProcess sim({"--record", record});
  RawSocket ctl(sim.port()), other(sim.port());
  ASSERT_EQ(ctl.call("acquireControl", {{"watchdog_s", 0.2}})["result"], true);
  ASSERT_EQ(ctl.call("setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", rarmMoved(0.5)}, {"tm", 10.0}})["result"],
            true);
  for (int i = 0; i < 10; ++i) {  // a heartbeat every 50 ms keeps it moving
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE(ctl.call("isEmpty").contains("result"));
  }
  EXPECT_TRUE(readStops(record).empty()) << "stopped while the heartbeat came";
  const auto last_ms = wallMs();  // the last heartbeat: silence from here
  const json stop = awaitStop(record, "watchdog");
  ASSERT_FALSE(stop.is_null()) << "no watchdog stop";
  EXPECT_TRUE(stop["moving"].get<bool>());
  EXPECT_LT(stop["wall_ms"].get<std::int64_t>() - last_ms, 200 + 100) << stop.dump();
  expectStill(other);
  EXPECT_EQ(other.call("servoOn")["result"], true) << "control was not released";
  EXPECT_EQ(ctl.call("acquireControl", {{"watchdog_s", 0.0}})["error"]["code"], -32602);
}

TEST(SimulatorSafety, TheDelayFaultSlowsCommandsButNotTheStop) {
  SimProcess sim({"--delay-ms", "300"});
  RawSocket s(sim.port());
  auto t0 = Clock::now();
  EXPECT_TRUE(s.call("getJointAngles").contains("result"));
  EXPECT_GE(Clock::now() - t0, std::chrono::milliseconds(300));
  t0 = Clock::now();
  EXPECT_EQ(s.call("emergencyStop")["result"], true);
  EXPECT_LT(Clock::now() - t0, std::chrono::milliseconds(100));
}

TEST(SimulatorSafety, IdleConnectionsDoNotLockOthersOutAndStopIsServedWhenFull) {
  SimProcess sim({"--max-clients", "8", "--idle-timeout", "1"});
  std::vector<std::unique_ptr<RawSocket>> idle;
  for (int i = 0; i < 8; ++i) idle.push_back(std::make_unique<RawSocket>(sim.port()));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // all eight accepted
  RawSocket extra(sim.port());
  const auto t0 = Clock::now();
  EXPECT_EQ(extra.call("emergencyStop", json::object(), 1.0)["result"], true);
  EXPECT_LT(Clock::now() - t0, std::chrono::milliseconds(100));
  EXPECT_EQ(extra.call("getJointAngles")["result"]["angles"].size(),
            static_cast<std::size_t>(hironx()->variableCount()));
  EXPECT_EQ(extra.call("servoOn")["error"]["code"], -32004) << "an over-limit connection commanded the robot";
  EXPECT_TRUE(extra.closedByServer(2.0)) << "the over-limit connection was kept";
  for (auto& s : idle) EXPECT_TRUE(s->closedByServer(2.0)) << "an idle connection was kept";
  RawSocket now_served(sim.port());
  EXPECT_EQ(now_served.call("servoOn")["result"], true);
}

TEST(SimulatorSafety, SubscriberThatNeverReadsIsDroppedAndTheMotionKeepsItsPace) {
  SimProcess sim({});
  RawSocket lazy(sim.port(), 4096);
  lazy.send(R"({"jsonrpc": "2.0", "id": 1, "method": "subscribe", "params": {"period": 0.005}})"
            "\n");
  RawSocket ctl(sim.port());
  ASSERT_EQ(ctl.call("setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", rarmMoved(0.3)}, {"tm", 20.0}})["result"],
            true);
  const double sim0 = ctl.call("getJointAngles")["result"]["time"].get<double>();
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(std::chrono::seconds(6));  // the lazy one's buffers fill, and it falls 2 s behind
  const double sim1 = ctl.call("getJointAngles")["result"]["time"].get<double>();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_NEAR(sim1 - sim0, wall, 0.05 * wall) << "the motion lost its real-time pace";
  EXPECT_TRUE(lazy.closedByServer(2.0)) << "the subscriber that never reads was kept";
}

TEST(SimulatorSafety, DeeplyNestedLinesAreRefusedBeforeParsing) {
  SimProcess sim({});
  RawSocket s(sim.port());
  for (const std::string& open : {std::string("["), std::string("{\"a\":")}) {
    std::string deep;
    while (deep.size() < 200'000) deep += open;
    s.send(deep + "\n");
    const json r = s.readJson();
    ASSERT_FALSE(r.is_discarded()) << "no answer to a deep line";
    EXPECT_EQ(r["error"]["code"], -32600);
    EXPECT_NE(r["error"]["message"].get<std::string>().find("nesting deeper than 16"), std::string::npos);
  }
  EXPECT_EQ(s.call("getJointAngles")["result"]["angles"].size(), static_cast<std::size_t>(hironx()->variableCount()));
}

TEST(SimulatorSafety, NumbersOutOfRangeAreRefusedAndNothingMoves) {
  SimProcess sim({"--time-scale", "50"});
  RawSocket s(sim.port());
  const json before = angles(s);
  const json arm = groupAngles(before, "rarm");
  const std::vector<std::pair<std::string, json>> bad{
      {"setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", arm}, {"tm", 1e9}}},
      {"setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", arm}, {"tm", 0.0}}},
      {"setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", arm}, {"tm", -1.0}}},
      {"setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", arm}, {"tm", "1"}}},
      {"setJointAnglesOfGroup", {{"group", 7}, {"angles", arm}, {"tm", 1.0}}},
      {"setJointAnglesSequenceOfGroup", {{"group", "rarm"}, {"angles", {arm, arm}}, {"tms", {1.0, 1e9}}}},
      {"setJointAnglesSequenceOfGroup", {{"group", "rarm"}, {"angles", arm}, {"tms", 1.0}}},
      {"subscribe", {{"period", 0.0}}},
      {"subscribe", {{"period", 1e6}}},
      {"setHandWidth", {{"hand", "rhand"}, {"width", 10.0}, {"tm", 1.0}}},
      {"setHandWidth", {{"hand", "rhand"}, {"width", -1.0}, {"tm", 1.0}}},
      {"goInitial", {{"tm", 1e9}}},
      {"clearOfGroup", {{"group", "rarm"}, {"tm", -1.0}}},
  };
  for (const auto& [method, params] : bad) {
    EXPECT_EQ(s.call(method, params)["error"]["code"], -32602) << method << " " << params.dump();
  }
  s.send(R"({"jsonrpc": "2.0", "id": 1, "method": "goInitial", "params": {"tm": NaN}})"
         "\n");
  EXPECT_EQ(s.readJson()["error"]["code"], -32700);
  s.send(R"({"jsonrpc": "2.0", "id": 2, "method": "goInitial", "params": {"tm": 1e400}})"
         "\n");
  EXPECT_TRUE(s.readJson().contains("error"));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(angles(s), before);
}

TEST(SimulatorSafety, GoInitialIsCheckedForEveryGroupBeforeAnyMoves) {
  SimProcess sim({"--time-scale", "50"});
  RawSocket s(sim.port());
  const auto& robot = *hironx();
  // The right arm 0.8 rad away from the initial pose and the torso a little: goInitial in a time
  // the torso could make but the right arm could not.
  const Eigen::VectorXd initial = robot.namedPose("initial");
  const int arm_joint = robot.groupNamed("rarm").variables[0], chest = robot.groupNamed("torso").variables[0];
  const double tm = 0.8 / (1.5 * robot.velocityLimits()[arm_joint]);
  auto arm = groupAngles(initial, "rarm");
  arm[0] += initial[arm_joint] + 0.8 <= robot.upperLimits()[arm_joint] ? 0.8 : -0.8;
  auto torso = groupAngles(initial, "torso");
  torso[0] += 0.5 * robot.velocityLimits()[chest] * tm;
  ASSERT_EQ(s.call("goInitial", {{"tm", 5.0}})["result"], true);
  ASSERT_EQ(s.call("setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", arm}, {"tm", 5.0}})["result"], true);
  ASSERT_EQ(s.call("setJointAnglesOfGroup", {{"group", "torso"}, {"angles", torso}, {"tm", 5.0}})["result"], true);
  ASSERT_EQ(s.call("waitInterpolationOfGroup", {{"group", "rarm"}})["result"], true);
  ASSERT_EQ(s.call("waitInterpolationOfGroup", {{"group", "torso"}})["result"], true);
  const json before = angles(s);
  const json r = s.call("goInitial", {{"tm", tm}});
  EXPECT_EQ(r["error"]["code"], -32001) << r.dump();
  EXPECT_NE(r.dump().find("RARM_JOINT0"), std::string::npos) << r.dump();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(angles(s), before) << "a group moved although the command was refused";
}

TEST(SimulatorSafety, SelfCollidingMotionIsRefusedWithoutAScene) {
  SimProcess sim({"--time-scale", "50"});
  RawSocket s(sim.port());
  const json before = angles(s);
  // The right arm folded into the chest (`cellplan robot check --set rarm=1,-1,-2.7,0,0,0`).
  const json r = s.call("setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", {1, -1, -2.7, 0, 0, 0}}, {"tm", 30.0}});
  EXPECT_EQ(r["error"]["code"], -32006) << r.dump();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(angles(s), before);
}

TEST(SimulatorSafety, AlarmIsRaisedOnceAndServoOnMakesTheRobotUsableAgain) {
  const std::string record = recordFile("alarm");
  SimProcess sim({"--time-scale", "50", "--alarm-after", "1", "--record", record});
  RawSocket s(sim.port());
  const json arm = groupAngles(angles(s), "rarm");
  auto move = [&] { return s.call("setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", arm}, {"tm", 0.1}}); };
  EXPECT_EQ(move()["result"], true);
  EXPECT_EQ(move()["error"]["code"], -32003);
  EXPECT_EQ(move()["error"]["code"], -32003) << "the alarm stays until servoOn";
  EXPECT_EQ(s.call("servoOn")["result"], true);
  EXPECT_EQ(move()["result"], true);
  EXPECT_EQ(move()["result"], true);
  EXPECT_FALSE(awaitStop(record, "alarm").is_null());
}

}  // namespace
}  // namespace cellplan::execution
