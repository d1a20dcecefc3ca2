#include "execution/timed_plan.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace cellplan::execution {

std::vector<PlanSample> TimedPlan::curveSamples(double dt) const {
  if (!(dt > 0.0)) throw std::invalid_argument("a plan is sampled at a positive period, not " + std::to_string(dt));
  std::vector<PlanSample> out;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const TimedPath& path = steps[i].path;
    std::vector<double> times;
    for (const auto& [t, q] : path.sample(dt)) times.push_back(t);
    const std::vector<double>& at = path.waypointTimes();
    for (std::size_t k = 0; k < at.size(); ++k) {
      times.push_back(at[k]);
      if (k + 1 < at.size()) times.push_back(0.5 * (at[k] + at[k + 1]));
    }
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end()), times.end());
    for (double t : times) {
      PlanSample s{i, steps[i].start + t, {}, {}};
      path.evaluate(t, s.q, &s.qd);
      out.push_back(std::move(s));
    }
  }
  return out;
}

TimedPlan timePlan(const planning::Plan& plan, const TimingLimits& limits) {
  TimedPlan timed;
  double start = 0.0;
  for (const auto& step : plan.steps) {
    timed.steps.push_back({start, parameterize(step.path, limits)});
    start += timed.steps.back().path.duration();
  }
  return timed;
}

}  // namespace cellplan::execution
