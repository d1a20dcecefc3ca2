#pragma once
// What a robot engineer checks in a plan: every joint's position and velocity over the plan's time
// against its limits (position limits and velocity limits from the robot model, and the velocity
// cap the run was timed to), both arms side by side, each hand's opening, the body's joints that
// move, the plan's steps marked on the time axis. Drawn once as SVG (the report's page) and once
// as a picture (for print), from the same layout.

#include <string>

#include "execution/time_parameterization.h"
#include "execution/timed_plan.h"
#include "geometry/image.h"
#include "geometry/robot_model.h"

namespace cellplan::app {

struct JointPlotInput {
  const geometry::RobotModel* robot = nullptr;
  const execution::TimedPlan* timed = nullptr;      // the plan as the executor runs it
  const execution::TimingLimits* limits = nullptr;  // the caps it was timed to
  double sample_period = 0.05;  // s; every waypoint and segment middle is sampled too (curveSamples)
};

// One <svg> element. Each panel's time cursor is a <line class="cursor"> with data-x0 and data-x1,
// its x at the plan's start and end (the svg's data-duration, s): the page moves it with its timeline.
std::string jointPlotsSvg(const JointPlotInput& input);
geometry::Image<geometry::Rgb> jointPlotsPicture(const JointPlotInput& input);

}  // namespace cellplan::app
