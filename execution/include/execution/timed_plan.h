#pragma once
// A plan's steps timed one after the other as the executor runs them: each step parameterised on
// its own (execution::parameterize), at rest where one step ends and the next starts. What a
// plan's timeline (the console's, the report's) and its joint plots are drawn from.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "execution/time_parameterization.h"
#include "planning/plan.h"

namespace cellplan::execution {

struct TimedStep {
  double start = 0.0;  // s from the plan's start
  TimedPath path;
};

// One moment of the plan: the step it is in, the time from the plan's start, the configuration
// and its velocity.
struct PlanSample {
  std::size_t step = 0;
  double t = 0.0;
  Eigen::VectorXd q, qd;
};

struct TimedPlan {
  std::vector<TimedStep> steps;  // one per plan step, in order

  double duration() const { return steps.empty() ? 0.0 : steps.back().start + steps.back().path.duration(); }
  // Each step sampled every dt from its start (TimedPath::sample), plus every waypoint and the
  // middle of every segment between two (where a segment that starts and ends at rest is
  // fastest): a curve through these misses no peak of a joint's velocity however short its
  // segments. In time order; a step's end and the next one's start both appear.
  std::vector<PlanSample> curveSamples(double dt) const;
};

// Throws std::invalid_argument as parameterize does (a step without waypoints).
TimedPlan timePlan(const planning::Plan& plan, const TimingLimits& limits);

}  // namespace cellplan::execution
