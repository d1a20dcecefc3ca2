#pragma once
// Robot configurations and poses as a user types them on the command line.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/robot_model.h"

namespace cellplan::app {

// The default robot: $CELLPLAN_DATASETS/robots/hironx/hironx.robot.json, else the source tree's.
std::string defaultRobotPath();

// The default cell's recording and task (`cellplan run` and `cellplan bench` start from them), in
// the source tree's datasets/.
std::string defaultRecordingPath();
std::string defaultTaskPath();
std::string defaultCellConfigPath();  // the default cell's cell.yaml

// Another of the project's programs (hironx-sim) beside the running one.
std::string siblingProgram(const std::string& name);

struct ConfigurationInput {
  std::string pose;                 // named pose to start from; empty: "initial" if defined, else neutral
  std::vector<double> q;            // all variables in order (replaces the pose)
  std::vector<std::string> set;     // NAME=VALUE, a joint or a group (GROUP=v1,v2,...)
  bool degrees = false;             // values in degrees instead of radians
};

// Throws InputError naming the offending value.
Eigen::VectorXd resolveConfiguration(const geometry::RobotModel& robot, const ConfigurationInput& input);

std::string formatPose(const geometry::Pose& T);  // "xyz [x y z] m, rpy [r p y] rad"

}  // namespace cellplan::app
