#include "perception/joint_states.h"

#include <algorithm>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "geometry/errors.h"
#include "text_listing.h"

namespace cellplan::perception {

using geometry::InputError;

JointStates readJointStates(const std::filesystem::path& file) {
  const std::vector<ListLine> lines = readListing(file);
  if (lines.empty()) throw InputError(file.string() + ": no header line 'timestamp JOINT...'");
  const ListLine& header = lines.front();
  if (header.fields.front() != "timestamp" || header.fields.size() < 2)
    throw InputError(at(file, header.line) + ": expected the header 'timestamp JOINT...' before the samples");
  JointStates states{file, {header.fields.begin() + 1, header.fields.end()}, {}};
  std::set<std::string> seen;
  for (const std::string& name : states.names)
    if (!seen.insert(name).second) throw InputError(at(file, header.line) + ": joint '" + name + "' named twice");

  for (auto l = lines.begin() + 1; l != lines.end(); ++l) {
    if (l->fields.size() != states.names.size() + 1)
      throw InputError(at(file, l->line) + ": " + std::to_string(l->fields.size()) + " fields, the header has " +
                       std::to_string(states.names.size() + 1) + " (timestamp and one per joint)");
    JointStateSample sample{toNumber(l->fields[0], file, l->line), {}, l->line};
    if (!states.samples.empty() && sample.timestamp <= states.samples.back().timestamp)
      throw InputError(at(file, l->line) + ": timestamps out of order");
    for (auto f = l->fields.begin() + 1; f != l->fields.end(); ++f)
      sample.positions.push_back(toNumber(*f, file, l->line));
    states.samples.push_back(std::move(sample));
  }
  if (states.samples.empty()) throw InputError(file.string() + ": a header and no samples");
  return states;
}

const JointStateSample* nearestJointState(const JointStates& states, double t) {
  return nearestInTime(states.samples, t, kMaxJointStateOffset);
}

std::vector<Eigen::VectorXd> jointConfigurations(const JointStates& states, const geometry::RobotModel& robot) {
  const std::string file = states.file.string();
  std::vector<int> variable_of;  // per column
  for (const std::string& name : states.names) {
    const auto id = robot.findJoint(name);
    if (!id) throw InputError(file + ": joint '" + name + "' is not a joint of robot '" + robot.name() + "'");
    const geometry::Joint& joint = robot.joint(*id);
    if (!joint.variable)
      throw InputError(file + ": joint '" + name + "' is " + (joint.mimic ? "a mimic joint" : "fixed") +
                       " (no angle of its own): list the robot's configuration variables only");
    variable_of.push_back(*joint.variable);
  }
  for (int v = 0; v < robot.variableCount(); ++v)
    if (std::find(variable_of.begin(), variable_of.end(), v) == variable_of.end())
      throw InputError(file + ": no column for joint '" + robot.variableName(v) + "' of robot '" + robot.name() + "'");

  std::vector<Eigen::VectorXd> configurations;
  for (const JointStateSample& s : states.samples) {
    Eigen::VectorXd q(robot.variableCount());
    for (std::size_t c = 0; c < variable_of.size(); ++c) q[variable_of[c]] = s.positions[c];
    if (const auto why = robot.limitViolation(q, kJointLimitTolerance))
      throw InputError(at(states.file, s.line) + ": " + *why);
    configurations.push_back(std::move(q));
  }
  return configurations;
}

std::string jointStatesText(const geometry::RobotModel& robot, const std::vector<double>& timestamps,
                            const std::vector<Eigen::VectorXd>& configurations, const std::string& comment) {
  if (timestamps.size() != configurations.size())
    throw std::invalid_argument("jointStatesText: " + std::to_string(timestamps.size()) + " timestamps, " +
                                std::to_string(configurations.size()) + " configurations");
  std::string text = "# " + comment + "\ntimestamp";
  for (int v = 0; v < robot.variableCount(); ++v) text += " " + robot.variableName(v);
  text += "\n";
  char number[64];
  for (std::size_t i = 0; i < timestamps.size(); ++i) {
    if (configurations[i].size() != robot.variableCount())
      throw std::invalid_argument("jointStatesText: a configuration of " + std::to_string(configurations[i].size()) +
                                  " values for robot '" + robot.name() + "' of " +
                                  std::to_string(robot.variableCount()));
    std::snprintf(number, sizeof number, "%.6f", timestamps[i]);
    text += number;
    for (const double x : configurations[i]) {
      std::snprintf(number, sizeof number, " %.10g", x);
      text += number;
    }
    text += "\n";
  }
  return text;
}

}  // namespace cellplan::perception
