#pragma once
// The real HiroNX controller's motion pattern files (.pos, played by SequencePlayer's
// loadPattern): one line per time point, "time q0 ... q14", seconds from the pattern's start and
// radians of the 15 body joints in the controller's order (torso, head, rarm, larm).

#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "execution/motion_check.h"
#include "execution/time_parameterization.h"
#include "geometry/robot_model.h"
#include "planning/plan.h"

namespace cellplan::execution {

// Configuration indices of the controller's joints: the torso, head, rarm and larm groups.
// Throws InputError when the robot lacks one of them.
std::vector<int> controllerJoints(const geometry::RobotModel& robot);

struct PosPattern {
  std::vector<double> times;
  std::vector<Eigen::VectorXd> angles;  // controller order
};

// Samples the path every dt (and its last point). Written atomically.
void writePos(const std::filesystem::path& file, const geometry::RobotModel& robot, const TimedPath& path, double dt);
// A plan for the real controller, into `folder` (which must exist): one .pos file per step
// (step_NN_KIND.pos), sequence.txt with their order and the hand widths to set between them, and
// trajectory.json. The plan is checked with `checker` first at the files' own sampling (throws
// its ControllerError, nothing written). Returns the seconds of motion.
double writePosFiles(const std::filesystem::path& folder, const MotionChecker& checker, const planning::Plan& plan,
                     const TimingLimits& limits, double dt = 0.05);

// Throws InputError naming the file and line: not numbers, wrong count, time not increasing.
PosPattern readPos(const std::filesystem::path& file, std::size_t joints = 15);

}  // namespace cellplan::execution
