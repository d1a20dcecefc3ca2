#pragma once
// Robot configurations, poses and numbers as a user types them on the command line.

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/input_checks.h"
#include "geometry/robot_model.h"

namespace cellplan::app {

// The default robot: $CELLPLAN_DATASETS/robots/hironx/hironx.robot.json, else the source tree's.
std::string defaultRobotPath();
// A robot of the datasets by its name (cell.yaml's `robot`, run's --robot): robots/NAME/NAME.robot.json.
// Throws InputError listing the known names for another.
std::string robotPathNamed(const std::string& name);

// The default cell's recording and task (`cellplan run` and `cellplan bench` start from them), in
// the source tree's datasets/.
std::string defaultRecordingPath();
std::string defaultTaskPath();
std::string defaultCellConfigPath();  // the default cell's cell.yaml
std::string defaultCellScenePath();   // the default cell's scene.json

// Another of the project's programs (hironx-sim) beside the running one.
std::string siblingProgram(const std::string& name);

struct ConfigurationInput {
  std::string pose;              // named pose to start from; empty: "initial" if defined, else neutral
  std::vector<double> q;         // all variables in order (replaces the pose)
  std::vector<std::string> set;  // NAME=VALUE, a joint or a group (GROUP=v1,v2,...)
  bool degrees = false;          // values in degrees instead of radians
};

// Throws InputError naming the offending value.
Eigen::VectorXd resolveConfiguration(const geometry::RobotModel& robot, const ConfigurationInput& input);

std::string formatPose(const geometry::Pose& T, bool degrees = false);  // the angles in degrees with --deg

// The one check of every numeric option: a finite number in [lo, hi] (its help says the range).
// CLI::PositiveNumber and CLI::Range let "nan" through; a bad value is a usage error, exit 2.
CLI::Validator finiteNumberIn(double lo, double hi);
inline CLI::Validator finiteNumberIn(geometry::NumberRange range) { return finiteNumberIn(range.lo, range.hi); }
// A random seed: a whole number from 0 to 2^64 - 1 (CLI11 wraps a negative one round).
inline CLI::Validator seedRange() { return finiteNumberIn(0, 18446744073709551615.0); }
// --unknown obstacle|free: whether the space no view observed is an obstacle (perception/perceive.h).
void addUnknownOption(CLI::App& cmd, std::string& unknown);
// --depth-topic / --info-topic: which of a bag's topics to read (perception/dataset_reader.h).
void addBagTopicOptions(CLI::App& cmd, std::string& depth_topic, std::string& info_topic);

// An output file option: refused at parse time when it names a folder or a missing folder's file.
CLI::Validator outputFile();  // "xyz [x y z] m, rpy [r p y] rad"

}  // namespace cellplan::app
