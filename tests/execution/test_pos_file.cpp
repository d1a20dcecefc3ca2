// The .pos export as hrpsys plays it: lines at the controller's cycle, replayed line to line at
// rest by the interpolator's default Hoff-Arbib profile within the real velocity limits, the
// hands as separate calls of the written script.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "execution/controller.h"
#include "execution/pos_file.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "test_plans.h"
#include "test_support.h"

namespace cellplan::execution {
namespace {

using test::hironx;

// A model of hrpsys-base's interpolator (lib/util/interpolator.cpp) playing a pattern as
// interpolator::load does, written from its source independently of the writer: per line,
// setGoal in HOFFARBIB mode (the default) from the interpolator's state (x, v, a) to the line
// with goal velocity and acceleration zero over the line's time step, then the quintic followed
// to its end, where the next line starts from its state. Returns the highest speed of each
// joint, sampled 64 times per line (the quintic's own peak, not only the servo samples).
Eigen::VectorXd hrpsysReplayPeaks(const PosPattern& pattern) {
  const Eigen::Index n = pattern.angles.front().size();
  Eigen::VectorXd x = pattern.angles.front(), v = Eigen::VectorXd::Zero(n), a = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd peak = Eigen::VectorXd::Zero(n);
  for (std::size_t k = 1; k < pattern.times.size(); ++k) {
    const double T = pattern.times[k] - pattern.times[k - 1];
    for (Eigen::Index i = 0; i < n; ++i) {
      const double gx = pattern.angles[k][i], gv = 0.0, ga = 0.0;
      const double A = (gx - (x[i] + v[i] * T + (a[i] / 2.0) * T * T)) / (T * T * T);
      const double B = (gv - (v[i] + a[i] * T)) / (T * T);
      const double C = (ga - a[i]) / T;
      const double a0 = x[i], a1 = v[i], a2 = a[i] / 2.0, a3 = 10 * A - 4 * B + 0.5 * C, a4 = (-15 * A + 7 * B - C) / T,
                   a5 = (6 * A - 3 * B + 0.5 * C) / (T * T);
      for (int s = 1; s <= 64; ++s) {
        const double t = T * s / 64;
        peak[i] =
            std::max(peak[i], std::abs(a1 + 2 * a2 * t + 3 * a3 * t * t + 4 * a4 * t * t * t + 5 * a5 * t * t * t * t));
      }
      x[i] = a0 + a1 * T + a2 * T * T + a3 * T * T * T + a4 * T * T * T * T + a5 * T * T * T * T * T;
      v[i] = a1 + 2 * a2 * T + 3 * a3 * T * T + 4 * a4 * T * T * T + 5 * a5 * T * T * T * T;
      a[i] = 2 * a2 + 6 * a3 * T + 12 * a4 * T * T + 20 * a5 * T * T * T;
    }
  }
  return peak;
}

class PosExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("cellplan_pos_" + std::to_string(::getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::vector<std::filesystem::path> patterns() const {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir_))
      if (e.path().extension() == ".pos") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
  }
  // Every written pattern's lines one cycle apart, and its replay within each joint's real limit.
  void expectReplayWithinRealLimits() const {
    const auto& robot = *hironx();
    const auto joints = controllerJoints(robot);
    ASSERT_FALSE(patterns().empty());
    for (const auto& file : patterns()) {
      const PosPattern pattern = readPos(file);
      ASSERT_GE(pattern.times.size(), 2u) << file;
      EXPECT_EQ(pattern.times.front(), 0.0) << file;
      for (std::size_t k = 1; k < pattern.times.size(); ++k)
        ASSERT_NEAR(pattern.times[k] - pattern.times[k - 1], 0.005, 1e-12) << file << " line " << k + 1;
      const Eigen::VectorXd peak = hrpsysReplayPeaks(pattern);
      for (std::size_t j = 0; j < joints.size(); ++j) {
        EXPECT_LE(peak[static_cast<Eigen::Index>(j)], robot.velocityLimits()[joints[j]])
            << file.filename() << " " << robot.variableName(joints[j]);
      }
    }
  }
  std::filesystem::path dir_;
};

TEST(PosFile, TheControllerCycleIsTheRobotFiles) {
  EXPECT_EQ(controllerCycle(*hironx()), 0.005);  // hrpsys at 200 Hz, hironx.robot.json
  geometry::RobotDescription unsaid = hironx()->description();
  unsaid.controller.reset();
  EXPECT_THROW(controllerCycle(geometry::RobotModel(unsaid)), geometry::InputError);
}

TEST(PosFile, PatternLinesAreOneCycleApartOnThePathAndEndOnAWholeCycle) {
  const auto& robot = *hironx();
  const TimedPath timed = parameterize(test::rightPickAndPlace(robot).steps[4].path, timingLimits(robot));
  const auto points = patternPoints(timed, 0.005);
  const std::size_t lines = points.size() - 1;
  EXPECT_GE(0.005 * lines, timed.duration() - 1e-12);
  EXPECT_LT(0.005 * lines, timed.duration() + 0.005);
  const auto file = std::filesystem::temp_directory_path() / ("cellplan_" + std::to_string(::getpid()) + ".pos");
  writePos(file, robot, points);
  const PosPattern pattern = readPos(file);
  std::filesystem::remove(file);
  const auto joints = controllerJoints(robot);
  ASSERT_EQ(pattern.times.size(), points.size());
  Eigen::VectorXd q;
  for (std::size_t k = 0; k < pattern.times.size(); ++k) {
    EXPECT_NEAR(pattern.times[k], 0.005 * k, 1e-12);
    timed.evaluate(timed.duration() * k / lines, q);  // the path, stretched by under a cycle onto the grid
    for (std::size_t j = 0; j < joints.size(); ++j)
      EXPECT_NEAR(pattern.angles[k][static_cast<Eigen::Index>(j)], q[joints[j]], 1e-9);
  }
}

TEST(PosFile, TheReplayModelPeaksAtTheHoffArbibRatioOnOneLine) {
  // One rest-to-rest line: the interpolator's quintic peaks at 1.875 x its mean speed, the
  // constant the writer uses (a cubic would give 1.5). Sampled 64 times: within 0.1%.
  PosPattern one{{0.0, 0.005}, {Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 0.004)}};
  EXPECT_NEAR(hrpsysReplayPeaks(one)[0] / (0.004 / 0.005), kHoffArbibPeak, 2e-3);
  // The writer's replayPeak on every joint moving 0.8 rad/s on average: the slowest body joint
  // (CHEST_JOINT0, 1.9199 rad/s) is the nearest its limit.
  const auto& robot = *hironx();
  const ReplayPeak peak = replayPeak(robot, {{0.0, Eigen::VectorXd::Zero(robot.variableCount())},
                                             {0.005, Eigen::VectorXd::Constant(robot.variableCount(), 0.004)}});
  EXPECT_EQ(robot.variableName(peak.variable), "CHEST_JOINT0");
  EXPECT_NEAR(peak.ratio, kHoffArbibPeak * 0.8 / 1.9199, 1e-9);
}

TEST_F(PosExportTest, ReplayedAsHrpsysDoesThePlanStaysWithinTheRealVelocityLimits) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  const PosExport written = writePosFiles(dir_, MotionChecker(hironx(), nullptr), plan, timingLimits(robot));
  EXPECT_TRUE(written.lowered.empty());  // 1.0 rad/s caps: 1.875 rad/s peaks, under every real limit
  EXPECT_EQ(written.patterns, 6u);       // grasp and release move the hand only: calls, no pattern
  EXPECT_EQ(patterns().size(), 6u);
  expectReplayWithinRealLimits();
}

// At caps above real limit / 1.875 the replay would break the real limit (the next test shows
// it): the export then times the plan slower on those joints, says which, and stays within.
TEST_F(PosExportTest, CapsTheReplayWouldBreakAreLoweredForTheExportAndNamed) {
  const auto& robot = *hironx();
  const planning::Plan plan = test::rightPickAndPlace(robot);
  TimingOptions fast;
  fast.max_velocity = 10.0;  // the real limits decide
  const PosExport written = writePosFiles(dir_, MotionChecker(hironx(), nullptr), plan, timingLimits(robot, fast));
  EXPECT_NE(std::find(written.lowered.begin(), written.lowered.end(), "RARM_JOINT0"), written.lowered.end());
  EXPECT_EQ(written.lowered.size(), 15u);  // the body's joints, not the fingers (no pattern holds them)
  expectReplayWithinRealLimits();
}

TEST(PosFile, WithoutTheLoweringTheReplayWouldBreakARealLimit) {
  // The counter-check of the lowering: a 2.5 rad swing of RARM_JOINT0 timed at its real limit
  // (3.002 rad/s; acceleration ample) and sampled at 5 ms, replayed line to line at rest, peaks
  // near 1.875 x the real limit at the swing's middle.
  const auto& robot = *hironx();
  TimingOptions fast;
  fast.max_velocity = 10.0, fast.max_acceleration = 50.0;
  Eigen::VectorXd a = robot.namedPose("initial"), b = a;
  const int j0 = robot.groupNamed("rarm").variables[0];
  a[j0] = -1.25, b[j0] = 1.25;
  const TimedPath timed = parameterize({a, b}, timingLimits(robot, fast));
  const ReplayPeak peak = replayPeak(robot, patternPoints(timed, 0.005));
  EXPECT_EQ(peak.variable, j0);
  EXPECT_GT(peak.ratio, 1.8);
  const TimedPath lowered = parameterize({a, b}, patternLimits(robot, timingLimits(robot, fast)));
  EXPECT_LE(replayPeak(robot, patternPoints(lowered, 0.005)).ratio, 1.0);
}

TEST_F(PosExportTest, TheScriptPlaysPatternsAndCallsTheHandsBetweenThemInThePlansOrder) {
  const auto& robot = *hironx();
  planning::Plan plan = test::rightPickAndPlace(robot);
  // The first transit also opens the hand on its way, as the planner's transits do.
  const int hand = robot.groupNamed("rhand").variables.front();
  plan.steps[0].path.front()[hand] = 0.02;
  plan.steps[0].path[1][hand] = 0.03;
  writePosFiles(dir_, MotionChecker(hironx(), nullptr), plan, timingLimits(robot));
  const std::string py = geometry::readTextFile(dir_ / "play.py");
  // In order: step 0's hand opens first (where the step starts), then its pattern; step 2
  // closes the hand (a call, no pattern), step 6 opens it.
  std::vector<std::string> expected{"robot.setHandWidth('rhand', 80, ",
                                    "robot.seq_svc.loadPattern(os.path.join(FOLDER, 'step_00_transit')",
                                    "robot.seq_svc.loadPattern(os.path.join(FOLDER, 'step_01_approach')",
                                    "robot.setHandWidth('rhand', 50, ",
                                    "'step_03_retreat'",
                                    "'step_04_transfer'",
                                    "'step_05_approach'",
                                    "robot.setHandWidth('rhand', 80, ",
                                    "'step_07_retreat'"};
  std::size_t at = 0;
  for (const auto& call : expected) {
    const std::size_t found = py.find(call, at);
    ASSERT_NE(found, std::string::npos) << "not after the previous call: " << call << "\n" << py;
    at = found + call.size();
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "step_02_grasp.pos"));
  // The patterns hold the 15 body joints, the hand at the width its step ends with.
  const PosPattern transit = readPos(dir_ / "step_00_transit.pos");
  EXPECT_EQ(transit.angles.front().size(), 15);
  const auto played = playedSteps(robot, plan);
  ASSERT_GE(played.size(), 2u);
  EXPECT_FALSE(played[0].pattern);
  EXPECT_EQ(played[0].step.path.back()[hand], 0.04);
  EXPECT_EQ(geometry::groupValues(robot.groupNamed("rarm"), played[0].step.path.back()),
            geometry::groupValues(robot.groupNamed("rarm"), plan.steps[0].path.front()));
  EXPECT_TRUE(played[1].pattern);
  for (const auto& q : played[1].step.path) EXPECT_EQ(q[hand], 0.04);
}

TEST_F(PosExportTest, NextageOpensAndClosesItsGrippersThroughTheirCalls) {
  geometry::RobotDescription nextage = hironx()->description();
  nextage.controller->hands = geometry::RobotDescription::HandCalls::kGripper;
  const auto robot = std::make_shared<const geometry::RobotModel>(nextage);
  writePosFiles(dir_, MotionChecker(robot, nullptr), test::rightPickAndPlace(*robot), timingLimits(*robot));
  const std::string py = geometry::readTextFile(dir_ / "play.py");
  const std::size_t close = py.find("robot._hands.gripper_r_close()"), open = py.find("robot._hands.gripper_r_open()");
  ASSERT_NE(close, std::string::npos) << py;
  ASSERT_NE(open, std::string::npos) << py;
  EXPECT_LT(close, open);
  EXPECT_EQ(py.find("setHandWidth"), std::string::npos);
}

TEST(PosFile, MalformedPatternsNameTheLine) {
  const auto file = std::filesystem::temp_directory_path() / ("cellplan_bad_" + std::to_string(::getpid()) + ".pos");
  const std::string good = "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {good + "0.1 0 0 0\n", ":2: 4 numbers"},
           {good + "0.1 0 x 0 0 0 0 0 0 0 0 0 0 0 0 0\n", ":2: 'x'"},
           {"1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n" + good, ":2: time goes back"},
           {good + good, ":2: time goes back or stands still"},  // hrpsys: a 1 s move
           {"", "no time points"}}) {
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

}  // namespace
}  // namespace cellplan::execution
