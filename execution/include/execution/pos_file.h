#pragma once
// The real HiroNX / NEXTAGE OPEN controller's motion pattern files (.pos, played by hrpsys's
// SequencePlayer, loadPattern): one line per time point, "time q0 ... q14", seconds from the
// pattern's start and radians of the 15 body joints in the controller's order (torso, head, rarm,
// larm). The hands are no joints of the pattern: they are separate calls of the written script.
//
// How hrpsys plays a pattern (hrpsys-base lib/util/interpolator.cpp, interpolator::load): each
// line is a goal of its own (go(line, t_line - t_previous)), reached by a fresh Hoff-Arbib move,
// the interpolator's default mode: the quintic from where the last goal left it, at rest, to the
// line, at rest (goal velocity and acceleration zero). A pattern every 50 ms therefore stops 20
// times a second. Written at the controller's own cycle (hrpsys runs at 200 Hz: 5 ms), each
// line is one servo step and the robot follows the sampled path; a repeated time would be taken
// as a move of at least 1 s (interpolator::calc_interpolation_time), so times strictly increase.
// A rest-to-rest quintic over dq in T peaks at 1.875 |dq| / T at its middle; the export keeps
// that replayed peak within each joint's real velocity limit (patternLimits).

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "execution/motion_check.h"
#include "execution/time_parameterization.h"
#include "geometry/robot_model.h"
#include "planning/plan.h"

namespace cellplan::execution {

// Peak speed of the Hoff-Arbib (minimum-jerk) rest-to-rest move over its mean speed: d/ds of
// 10 s^3 - 15 s^4 + 6 s^5 at s = 1/2. (A cubic's would be 1.5.)
inline constexpr double kHoffArbibPeak = 1.875;

// Configuration indices of the controller's joints: the torso, head, rarm and larm groups.
// Throws InputError when the robot lacks one of them.
std::vector<int> controllerJoints(const geometry::RobotModel& robot);

// The real controller's cycle from the robot file ("controller": {"cycle_s"}). Throws InputError
// when the file names none (a bare URDF).
double controllerCycle(const geometry::RobotModel& robot);

// A pattern's lines for a timed path, in executedPoints' form (each with the duration of the
// segment that ends there): exactly one every `cycle` from 0, the last on the first whole cycle
// at or after the path's end (the path slowed by less than a cycle to end there).
std::vector<std::pair<double, Eigen::VectorXd>> patternPoints(const TimedPath& path, double cycle);
Sampling patternSampling(double cycle);

// The limits a plan is timed with for a pattern: each joint's velocity cap lowered to its real
// limit / 1.875 where it is above that, so that the replay stays within the real limit (a line's
// mean speed is at most the path's peak). The names of the joints lowered go to *lowered.
TimingLimits patternLimits(const geometry::RobotModel& robot, const TimingLimits& limits,
                           std::vector<std::string>* lowered = nullptr);

// The highest speed of a pattern's replay (1.875 |dq| / T per line) over its joint's real limit.
struct ReplayPeak {
  double ratio = 0.0;  // peak / limit: within the limit when <= 1
  int variable = -1;   // configuration index of that joint
  double time = 0.0;   // s from the pattern's start, of the line it reaches
};
ReplayPeak replayPeak(const geometry::RobotModel& robot, const std::vector<std::pair<double, Eigen::VectorXd>>& points);

struct PosPattern {
  std::vector<double> times;
  std::vector<Eigen::VectorXd> angles;  // controller order
};

// The points as a pattern (the body joints only). Written atomically.
void writePos(const std::filesystem::path& file, const geometry::RobotModel& robot,
              const std::vector<std::pair<double, Eigen::VectorXd>>& points);

// The plan as the real controller plays it: each step split into what the hands do (a call each,
// where the step starts) and what the body does (a pattern, the hands at their width for the
// step's end). Steps of neither are dropped. Each played step keeps its plan step's index.
struct PlayedStep {
  std::size_t plan_step = 0;
  bool pattern = false;  // the body moves (a .pos file); else the hands (calls)
  planning::PlanStep step;
};
std::vector<PlayedStep> playedSteps(const geometry::RobotModel& robot, const planning::Plan& plan);

struct PosExport {
  double motion_s = 0.0;             // patterns and hand calls, end to end
  std::size_t patterns = 0;          // .pos files written
  std::vector<std::string> lowered;  // joints timed below their cap for the replay (patternLimits)
};
// A plan for the real controller, into `folder` (which must exist): one .pos file per step that
// moves the body (step_NN_KIND.pos), play.py (the Python script that plays them in order from
// the robot's console, the hands as separate calls between them), sequence.txt (the same order,
// to read) and trajectory.json. The plan is checked first as it will be played, each pattern at
// the controller's cycle (throws its ControllerError, nothing written), and the replay's peak
// against the real limits. Throws InputError when the robot file names no controller cycle.
PosExport writePosFiles(const std::filesystem::path& folder, const MotionChecker& checker, const planning::Plan& plan,
                        const TimingLimits& limits);

// Throws InputError naming the file and line: not numbers, wrong count, time not increasing.
PosPattern readPos(const std::filesystem::path& file, std::size_t joints = 15);

}  // namespace cellplan::execution
