#pragma once
// trajectory.json (DESIGN.md): a plan's timed motion per step and joint group, positions with
// time from the step's start, as the ROS bridge's FollowJointTrajectory takes them (every joint
// of the group in each point).

#include <filesystem>

#include "execution/motion_check.h"
#include "execution/time_parameterization.h"
#include "planning/plan.h"

namespace cellplan::execution {

// Checks the plan with `checker` first (throws its ControllerError, nothing written), since a
// trajectory file is one route to a robot.
void writeTrajectory(const std::filesystem::path& file, const MotionChecker& checker, const planning::Plan& plan,
                     const TimingLimits& limits, double sample_period = 0.05);

}  // namespace cellplan::execution
