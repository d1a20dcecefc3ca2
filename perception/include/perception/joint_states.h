#pragma once
// joint_states.txt: the robot's joint angles over a recording, beside its depth.txt, so that the
// robot self-filter (robot_filter.h) knows where the links were when each frame was taken. This
// header is the format's reference.
//
//   # comment and blank lines anywhere, as in the TUM listings
//   timestamp CHEST_JOINT0 HEAD_JOINT0 HEAD_JOINT1 RARM_JOINT0 ... LHAND_FINGER_JOINT0
//   1.000000 0 0 0 -0.010471975512 ...
//   1.033333 0 0 0 -0.010471975512 ...
//
// - The header is the first line that is not a comment: the word `timestamp`, then joint names,
//   each once. Against the robot (jointConfigurations) they must be exactly the robot's
//   configuration variables (its moving joints that do not mimic another, `cellplan robot info`
//   lists them), in any order: a joint of another robot, a fixed or mimic joint, or a missing one is
//   refused, since a filter that guesses a joint's angle removes the wrong points.
// - Then one sample a line: seconds on the clock of depth.txt's timestamps, then each header
//   joint's position (rad; m for a prismatic joint), finite and within the joint's limits (to
//   kJointLimitTolerance), samples in strictly increasing time.
// - A depth frame takes the sample nearest its timestamp, which must lie within
//   kMaxJointStateOffset of it (a robot's joint-state stream runs at 100 Hz or more).
// Only TUM folders carry one (the frames of a PCD folder have no timestamps). A recording without
// it is taken with the robot at its named pose "initial" (robot_filter.h says so in the notes).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "geometry/robot_model.h"

namespace cellplan::perception {

// The association window: at a joint speed of 0.5 rad/s, 0.02 s is 10 mrad, 6 mm at the end of
// the HiroNX's 0.6 m arm, well within the filter's padding. The same window TUM's associate.py
// gives depth frames and poses.
constexpr double kMaxJointStateOffset = 0.02;
// Written values are rounded to 10 significant digits: an angle at its limit may read back a
// micro-radian beyond it (0.6 um at the arm's end).
constexpr double kJointLimitTolerance = 1e-6;

struct JointStateSample {
  double timestamp = 0.0;
  std::vector<double> positions;  // in the header's order
  int line = 0;                   // in the file, for messages
};

struct JointStates {
  std::filesystem::path file;
  std::vector<std::string> names;  // the header's joint names, in column order
  std::vector<JointStateSample> samples;
};

// Throws InputError naming the file and line: no header, a header that does not start with
// `timestamp` or names a joint twice, a line with another number of fields than the header, a
// value that is not a finite number, timestamps not strictly increasing, no samples.
JointStates readJointStates(const std::filesystem::path& file);

// The sample nearest `t` within kMaxJointStateOffset, or nullptr.
const JointStateSample* nearestJointState(const JointStates& states, double t);

// Every sample as a configuration of `robot` (its configuration vector). Throws InputError naming
// the file (and line): a header name that is not a configuration variable of the robot, a
// variable without a column, a position outside its joint's limits.
std::vector<Eigen::VectorXd> jointConfigurations(const JointStates& states, const geometry::RobotModel& robot);

// The file's text for configurations of `robot` at the given timestamps (6 decimals, as depth.txt
// writes them), the header naming the robot's configuration variables in its order; `comment`
// (without '#') heads it. What readJointStates reads back.
std::string jointStatesText(const geometry::RobotModel& robot, const std::vector<double>& timestamps,
                            const std::vector<Eigen::VectorXd>& configurations, const std::string& comment);

}  // namespace cellplan::perception
