#pragma once
// trajectory.json (DESIGN.md): a plan's timed motion per step and joint group, positions with
// time from the step's start, as the ROS bridge's FollowJointTrajectory takes them (every joint
// of the group in each point).

#include <filesystem>

#include "execution/time_parameterization.h"
#include "planning/plan.h"

namespace cellplan::execution {

void writeTrajectory(const std::filesystem::path& file, const geometry::RobotModel& robot, const planning::Plan& plan,
                     const TimingLimits& limits, double sample_period = 0.05);

}  // namespace cellplan::execution
