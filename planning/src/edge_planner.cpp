#include "planning/edge_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace cellplan::planning {

double motionSeconds(const std::vector<Eigen::VectorXd>& path) {
  double s = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) s += (path[k] - path[k - 1]).cwiseAbs().maxCoeff() / kEstimateSpeed;
  return s;
}

namespace {}  // namespace

double legSeconds(const Leg& leg, const std::vector<Eigen::VectorXd>& path) {
  return motionSeconds(path) + (isHandAction(leg.kind) ? kHandAction : 0.0);
}

double estimateSeconds(const Edge& edge) {
  double s = 0.0;
  for (const Leg& l : edge.legs) s += legSeconds(l, {l.from, l.to});
  return s;
}

MotionEdgePlanner::MotionEdgePlanner(const geometry::CollisionWorld& world, const ObjectModel& object,
                                     double resolution, double edge_time_limit)
    : world_(world),
      objects_(world, object),
      resolution_(resolution),
      edge_time_limit_(edge_time_limit),
      motion_(world),
      data_(world) {
  const geometry::RobotModel& robot = world.robot();
  for (const auto& arm : robot.arms()) {
    arm_variables_.push_back(robot.groups()[arm.group].variables);
    for (int v : arm.base_variables)
      if (std::find(chest_variables_.begin(), chest_variables_.end(), v) == chest_variables_.end())
        chest_variables_.push_back(v);
  }
}

// The arms a leg has to move: those whose joints differ between its ends, and the chest when it
// turns. The other arm keeps still, as an operator expects of a one-handed carry (planned over
// both arms, the sampling planner swung the idle arm about: a 30 cm carry of task 1 took 24.8 s).
std::vector<int> MotionEdgePlanner::movingVariables(const Leg& l) const {
  std::vector<int> variables;
  const auto differs = [&](const std::vector<int>& vars) {
    return std::any_of(vars.begin(), vars.end(), [&](int v) { return std::abs(l.from[v] - l.to[v]) > 1e-9; });
  };
  if (differs(chest_variables_)) variables = chest_variables_;
  for (const auto& vars : arm_variables_)
    if (differs(vars)) variables.insert(variables.end(), vars.begin(), vars.end());
  if (variables.empty()) {  // nothing to move: the leg's own arm, for the planner's checks
    const auto& vars = arm_variables_[static_cast<std::size_t>(std::max(l.arm, 0))];
    variables.assign(vars.begin(), vars.end());
  }
  return variables;
}

bool MotionEdgePlanner::plan(const ManipulationGraph& graph, Edge& e, std::uint64_t seed, double time_limit) {
  if (e.status != EdgeStatus::kUnknown) return e.status == EdgeStatus::kValid;
  const auto start = std::chrono::steady_clock::now();
  // The straight legs (approach, retreat, lift) first: they are cheap to check and fail most
  // often, so an edge that cannot be is found out before the sampling planner runs for it.
  std::vector<std::size_t> order(e.legs.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_partition(order.begin(), order.end(),
                        [&](std::size_t k) { return e.legs[k].straight || isHandAction(e.legs[k].kind); });
  std::vector<std::vector<Eigen::VectorXd>> paths(e.legs.size());
  for (std::size_t k : order) {
    const Leg& l = e.legs[k];
    MotionRequest request;
    // A carried object sweeps farther per radian than the arm's own links (it sits past the
    // hand): its legs are checked at half the step, that of the independent finer replay.
    request.resolution = l.object == LegObject::kHeld ? 0.5 * resolution_ : resolution_;
    const double used = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // The iterations decide; the time is a cap, generous so that a busy machine still gets them.
    request.time_limit = std::max(0.05, std::min(4 * edge_time_limit_, time_limit - used));
    request.seed = seed + k;
    request.variables = movingVariables(l);
    request.objects = objects_.of(graph, l);
    std::vector<Eigen::VectorXd> path;
    if (isHandAction(l.kind)) {
      path = {l.from, l.to};  // only a hand moves, onto or off the object
    } else if (l.straight) {
      int checks = 0;
      const bool free = straightLineFree(world_, data_, l.from, l.to, request, checks);
      checks_ += checks;
      if (free) path = {l.from, l.to};
    } else {
      const MotionResult m = motion_.plan(l.from, l.to, request);
      checks_ += m.collision_checks;
      if (m.found()) path = m.path;
    }
    if (path.empty()) {
      e.status = EdgeStatus::kInvalid;
      return false;
    }
    paths[k] = std::move(path);
  }
  e.paths = std::move(paths);
  e.status = EdgeStatus::kValid;
  e.seconds = 0.0;
  for (std::size_t k = 0; k < e.legs.size(); ++k) e.seconds += legSeconds(e.legs[k], e.paths[k]);
  return true;
}

}  // namespace cellplan::planning
