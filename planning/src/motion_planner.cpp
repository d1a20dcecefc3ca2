#include "planning/motion_planner.h"

#include <ompl/base/ProjectionEvaluator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <random>

#include "geometry/segment_check.h"
#include "ompl_seeding.h"

namespace cellplan::planning {
namespace ob = ompl::base;
namespace og = ompl::geometric;

std::string_view toString(MotionStatus status) {
  switch (status) {
    case MotionStatus::kStraightLine:
      return "straight line";
    case MotionStatus::kPlanned:
      return "planned";
    case MotionStatus::kStartInCollision:
      return "start in collision";
    case MotionStatus::kGoalInCollision:
      return "goal in collision";
    case MotionStatus::kOutsideLimits:
      return "outside joint limits";
    case MotionStatus::kTimeout:
      return "no path within the time limit";
  }
  return "?";
}

namespace {

// OMPL's default projection for SBL and KPIECE aborts on Debian 12's OMPL 1.5.2 (an Eigen
// assertion in DenseBase::resize): ours projects onto the first two moving joints, the shoulder's.
class ShoulderProjection : public ob::ProjectionEvaluator {
 public:
  explicit ShoulderProjection(const ob::StateSpace* space) : ob::ProjectionEvaluator(space) {}
  unsigned int getDimension() const override { return 2; }
  void defaultCellSizes() override { cellSizes_ = {0.2, 0.2}; }
  void project(const ob::State* state, Eigen::Ref<Eigen::VectorXd> projection) const override {
    const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    projection[0] = s->values[0];
    projection[1] = dimension_ > 1 ? s->values[1] : 0.0;
  }
  void setDimension(unsigned int d) { dimension_ = d; }

 private:
  unsigned int dimension_ = 2;
};

Eigen::VectorXd withMoving(const Eigen::VectorXd& base, const std::vector<int>& variables, const double* values) {
  Eigen::VectorXd q = base;
  for (std::size_t i = 0; i < variables.size(); ++i) q[variables[i]] = values[i];
  return q;
}

bool free(const geometry::CollisionWorld& world, geometry::CollisionData& data, const Eigen::VectorXd& q,
          const MotionRequest& request, int& checks) {
  ++checks;
  return !geometry::checkCollision(world, data, q, request.objects).collision;
}

class SeededSbl : public og::SBL {
 public:
  SeededSbl(const ob::SpaceInformationPtr& si, std::uint64_t seed) : og::SBL(si) {
    rng_.setLocalSeed(localSeed(seed, 1));
  }
};

}  // namespace

bool straightLineFree(const geometry::CollisionWorld& world, geometry::CollisionData& data, const Eigen::VectorXd& a,
                      const Eigen::VectorXd& b, const MotionRequest& request, int& checks) {
  const geometry::SegmentCheck r = geometry::checkSegment(world, data, a, b, request.objects);
  checks += r.configurations;
  return r.free;
}

SblMotionPlanner::SblMotionPlanner(const geometry::CollisionWorld& world) : world_(world), data_(world) {}
SblMotionPlanner::~SblMotionPlanner() = default;

MotionResult SblMotionPlanner::plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                                    const MotionRequest& request) {
  const auto begin = std::chrono::steady_clock::now();
  MotionResult result;
  auto finish = [&](MotionStatus status) {
    result.status = status;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    return result;
  };
  const geometry::RobotModel& robot = world_.robot();
  if (!robot.withinLimits(start, 1e-9) || !robot.withinLimits(goal, 1e-9)) return finish(MotionStatus::kOutsideLimits);
  if (!free(world_, data_, start, request, result.collision_checks)) return finish(MotionStatus::kStartInCollision);
  if (!free(world_, data_, goal, request, result.collision_checks)) return finish(MotionStatus::kGoalInCollision);
  if (straightLineFree(world_, data_, start, goal, request, result.collision_checks)) {
    result.path = {start, goal};
    return finish(MotionStatus::kStraightLine);
  }

  quietOnce();
  const auto dimension = static_cast<unsigned int>(request.variables.size());
  auto space = std::make_shared<ob::RealVectorStateSpace>(dimension);
  ob::RealVectorBounds bounds(dimension);
  for (unsigned int i = 0; i < dimension; ++i) {
    const int v = request.variables[i];
    bounds.setLow(i, robot.lowerLimits()[v]);
    bounds.setHigh(i, robot.upperLimits()[v]);
  }
  space->setBounds(bounds);
  auto projection = std::make_shared<ShoulderProjection>(space.get());
  projection->setDimension(dimension);
  space->registerDefaultProjection(projection);
  // Each sampler the planner allocates gets the next seed of this request's own sequence.
  auto samplers = std::make_shared<std::uint64_t>(0);
  space->setStateSamplerAllocator([seed = request.seed, samplers](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, localSeed(seed, 100 + (*samplers)++));
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&](const ob::State* s) {
    const auto* rv = s->as<ob::RealVectorStateSpace::StateType>();
    return free(world_, data_, withMoving(start, request.variables, rv->values), request, result.collision_checks);
  });
  // OMPL's resolution is a fraction of the space's extent (its diagonal for a box of joints):
  // an upper bound on the joint step of SBL's lazy checks; the path it returns is proved free
  // segment by segment below (straightLineFree), as every edge is.
  si->setStateValidityCheckingResolution(request.resolution / space->getMaximumExtent());
  si->setup();

  ob::ScopedState<> from(space), to(space);
  for (unsigned int i = 0; i < dimension; ++i) {
    from[i] = start[request.variables[i]];
    to[i] = goal[request.variables[i]];
  }
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(from, to);
  auto planner = std::make_shared<SeededSbl>(si, request.seed);
  planner->setProblemDefinition(pdef);
  planner->setup();
  // Stopped after a count of iterations, so that the same seed gives the same path on a busy
  // machine; the time limit only caps it.
  auto iterations = std::make_shared<int>(0);
  const ob::PlannerTerminationCondition counted(
      [iterations, limit = request.iterations] { return ++*iterations > limit; });
  const ob::PlannerStatus status = planner->solve(
      ob::plannerOrTerminationCondition(counted, ob::timedPlannerTerminationCondition(request.time_limit)));
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return finish(MotionStatus::kTimeout);

  auto& path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  // The sampler's path wanders; shortened until a round gains under 5 % (one shortcut pass left
  // task 1's carry out of the cage at 10 rad of joint travel).
  SeededSimplifier simplifier(si, request.seed);
  for (int round = 0; round < 6; ++round) {
    const double before = path.length();
    simplifier.reduceVertices(path);
    simplifier.shortcutPath(path);
    if (path.length() > 0.95 * before) break;
  }
  std::vector<Eigen::VectorXd> waypoints;
  for (std::size_t k = 0; k < path.getStateCount(); ++k) {
    waypoints.push_back(
        withMoving(start, request.variables, path.getState(k)->as<ob::RealVectorStateSpace::StateType>()->values));
  }
  waypoints.front() = start;
  waypoints.back() = goal;
  // The claim is ours to keep: every segment proved free.
  for (std::size_t k = 1; k < waypoints.size(); ++k) {
    if (!straightLineFree(world_, data_, waypoints[k - 1], waypoints[k], request, result.collision_checks)) {
      return finish(MotionStatus::kTimeout);
    }
  }
  result.path = std::move(waypoints);
  return finish(MotionStatus::kPlanned);
}

}  // namespace cellplan::planning
