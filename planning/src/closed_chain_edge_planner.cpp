#include "planning/closed_chain_edge_planner.h"

#include <ompl/base/ConstrainedSpaceInformation.h>
#include <ompl/base/Constraint.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/constraint/ProjectedStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "geometry/arm_ik.h"
#include "geometry/kinematics.h"
#include "ompl_seeding.h"
#include "planning/closed_chain.h"
#include "planning/leg_objects.h"
#include "planning/motion_planner.h"

namespace cellplan::planning {
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

using Config = Eigen::VectorXd;

// The planned chain is held to a tenth of what a carry may strain the object by (closed_chain.h),
// so that the execution's own sampling and the controller's interpolation stay well inside it.
constexpr double kRefinePosition = 0.1 * kChainPositionLimit;
constexpr double kRefineAngle = 0.1 * kChainAngleLimit;
// Newton's projection onto the chain stops within this (m and rad alike: 10 um, 0.6 mdeg).
constexpr double kProjectionTolerance = 1e-5;
// The object's straight path (lift, lowering) is followed in steps of at most this.
constexpr double kStraightStep = 0.002;             // m
constexpr double kStraightTurn = 0.5 * M_PI / 180;  // rad
// A step of the IK along a straight path that jumps farther than this has changed branch.
constexpr double kBranchJump = 0.2;        // rad
constexpr int kIterations = 3000;          // RRT-Connect's budget, counted (the same seed, the same path)
constexpr double kCarryReach = 0.5;        // rad each joint may stray beyond its two ends' range
constexpr unsigned int kNewtonSteps = 20;  // Newton's iterations per projection (it converges in a few, or not)

// The chain as OMPL's constraint: F(x) = the hands' relative pose minus the grasps', position and
// rotation (the rotation as the skew part of R_expected^T R, smooth about zero), over the
// moving variables x; the other joints as in `base`. Its Jacobian from the two TCPs' geometric
// Jacobians (OMPL's central differences cost 2n forward kinematics a column and slowed every
// projection twenty-fold).
class HandsKeepTheirPose : public ob::Constraint {
 public:
  HandsKeepTheirPose(const geometry::RobotModel& robot, const Config& base, std::vector<int> variables,
                     const geometry::Arm& a, const geometry::Arm& b, const geometry::Pose& T_a_b)
      : ob::Constraint(static_cast<unsigned int>(variables.size()), 6, kProjectionTolerance),
        robot_(robot),
        base_(base),
        variables_(std::move(variables)),
        a_(a),
        b_(b),
        T_a_b_(T_a_b),
        kinematics_(robot) {
    setMaxIterations(kNewtonSteps);
  }

  void function(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const override {
    const geometry::Pose T = handsRelativePose(robot_, kinematics_, full(x), a_, b_);
    out.head<3>() = T.translation() - T_a_b_.translation();
    const Eigen::Matrix3d R = T_a_b_.linear().transpose() * T.linear();
    out.tail<3>() = 0.5 * Eigen::Vector3d(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  }

  // d(F)/dx: with v, w the TCPs' linear and angular velocities in the world, the relative
  // position in a's frame moves by R_a^T (v_b - v_a - w_a x (p_b - p_a)) and the relative
  // rotation by R_a^T (w_b - w_a), seen in the expected rotation's frame near the chain.
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> out) const override {
    geometry::forwardKinematics(robot_, full(x), kinematics_);
    const geometry::Pose& Ta = kinematics_.linkPose(a_.tcp);
    const geometry::Pose& Tb = kinematics_.linkPose(b_.tcp);
    const Eigen::Matrix3d Ra_t = Ta.linear().transpose();
    const Eigen::Matrix3d Rs_t = T_a_b_.linear().transpose();
    out.setZero();
    for (std::size_t i = 0; i < variables_.size(); ++i) {
      const auto col = static_cast<Eigen::Index>(i);
      Eigen::Vector3d va = Eigen::Vector3d::Zero(), wa = va, vb = va, wb = va;
      if (const auto j = onChain(a_, variables_[i])) velocity(*j, Ta.translation(), va, wa);
      if (const auto j = onChain(b_, variables_[i])) velocity(*j, Tb.translation(), vb, wb);
      out.block<3, 1>(0, col) = Ra_t * (vb - va - wa.cross(Tb.translation() - Ta.translation()));
      out.block<3, 1>(3, col) = Rs_t * Ra_t * (wb - wa);
    }
  }

  Config full(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    Config q = base_;
    for (std::size_t i = 0; i < variables_.size(); ++i) q[variables_[i]] = x[static_cast<Eigen::Index>(i)];
    return q;
  }
  Config moving(const Config& q) const {
    Config x(static_cast<Eigen::Index>(variables_.size()));
    for (std::size_t i = 0; i < variables_.size(); ++i) x[static_cast<Eigen::Index>(i)] = q[variables_[i]];
    return x;
  }
  ChainError error(const Config& q) const {
    return chainError(T_a_b_, handsRelativePose(robot_, kinematics_, q, a_, b_));
  }

 private:
  // The revolute joint of `variable` on the arm's chain, if it is on it.
  std::optional<geometry::JointId> onChain(const geometry::Arm& arm, int variable) const {
    for (geometry::JointId j : arm.chain)
      if (robot_.joint(j).variable == variable) return j;
    return std::nullopt;
  }
  // A point p's velocity and the angular velocity about joint j at unit speed (the FK done).
  void velocity(geometry::JointId j, const Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& w) const {
    const geometry::Joint& joint = robot_.joint(j);
    const geometry::Pose& T_child = kinematics_.linkPose(joint.child);  // at the joint's origin, turned about its axis
    w = T_child.linear() * joint.axis;
    v = w.cross(p - T_child.translation());
  }

  const geometry::RobotModel& robot_;
  Config base_;
  std::vector<int> variables_;
  const geometry::Arm& a_;
  const geometry::Arm& b_;
  geometry::Pose T_a_b_;
  mutable geometry::KinematicsData kinematics_;  // scratch: the planner is single-threaded
};

}  // namespace

struct ClosedChainEdgePlanner::Impl {
  Impl(const geometry::CollisionWorld& w, const ObjectModel& o, double res, double limit)
      : world(w), objects(w, o), resolution(res), edge_time_limit(limit), data(w), kinematics(w.robot()) {
    const geometry::RobotModel& robot = w.robot();
    for (const auto& arm : robot.arms()) {
      ik.emplace_back(robot, arm.name);
      for (int v : arm.base_variables)
        if (std::find(variables.begin(), variables.end(), v) == variables.end()) variables.push_back(v);
    }
    for (const auto& arm : robot.arms())
      for (int v : robot.armGroup(arm).variables) variables.push_back(v);
  }

  bool planEdge(const ManipulationGraph& graph, Edge& e, std::uint64_t seed, double time_limit);
  std::pair<geometry::Pose, geometry::Pose> objectAtEnds(const Leg& l);
  std::vector<Config> follow(const Leg& l, const std::vector<geometry::Pose>& via, const MotionRequest& request);
  std::vector<Config> carry(const Leg& l, const HandsKeepTheirPose& chain, const MotionRequest& request,
                            std::uint64_t seed, double time_limit);
  std::vector<Config> onManifold(const Leg& l, const HandsKeepTheirPose& chain, const MotionRequest& request,
                                 std::uint64_t seed, double time_limit);
  bool refine(std::vector<Config>& path, const HandsKeepTheirPose& chain, const MotionRequest& request);
  const geometry::Arm& arm(int index) const { return world.robot().arms()[static_cast<std::size_t>(index)]; }

  const geometry::CollisionWorld& world;
  LegObjects objects;
  double resolution, edge_time_limit;
  geometry::CollisionData data;
  geometry::KinematicsData kinematics;
  std::vector<geometry::ArmIkSolver> ik;
  std::vector<int> variables;  // the chest, then each arm's joints: what a carry moves
  int checks = 0;
};

// Where the object is at the leg's start and end (by the holder's TCP).
std::pair<geometry::Pose, geometry::Pose> ClosedChainEdgePlanner::Impl::objectAtEnds(const Leg& l) {
  const geometry::Pose T_tcp_object = l.T_object_tcp.inverse();
  geometry::forwardKinematics(world.robot(), l.from, kinematics);
  const geometry::Pose T0 = kinematics.linkPose(arm(l.holder).tcp) * T_tcp_object;
  geometry::forwardKinematics(world.robot(), l.to, kinematics);
  return {T0, kinematics.linkPose(arm(l.holder).tcp) * T_tcp_object};
}

// The object along straight segments through `via` (its poses, the leg's start first and end
// last), both arms solved by IK at every step (each the solution nearest the step before), the
// chest where it is; empty when an arm does not reach, changes branch, or collides.
std::vector<Config> ClosedChainEdgePlanner::Impl::follow(const Leg& l, const std::vector<geometry::Pose>& via,
                                                         const MotionRequest& request) {
  const geometry::RobotModel& robot = world.robot();
  const geometry::Arm& a = arm(l.holder);
  const geometry::Arm& b = arm(l.touching);
  std::vector<Config> path{l.from};
  for (std::size_t k = 1; k < via.size(); ++k) {
    const geometry::Pose& T0 = via[k - 1];
    const geometry::Pose& T1 = via[k];
    const Eigen::Quaterniond r0(T0.linear()), r1(T1.linear());
    const int steps = static_cast<int>(std::ceil(std::max((T1.translation() - T0.translation()).norm() / kStraightStep,
                                                          r0.angularDistance(r1) / kStraightTurn)));
    for (int s = 1; s <= steps; ++s) {
      if (k + 1 == via.size() && s == steps) break;  // the leg's own end
      const double t = static_cast<double>(s) / steps;
      geometry::Pose T = geometry::Pose::Identity();
      T.linear() = r0.slerp(t, r1).toRotationMatrix();
      T.translation() = (1 - t) * T0.translation() + t * T1.translation();
      Config q = path.back();
      for (const auto& [hand, T_object_tcp] : {std::pair{&a, l.T_object_tcp}, std::pair{&b, *l.T_object_other_tcp}}) {
        const geometry::IkRequest ik_request{path.back()};
        const auto solutions =
            ik[static_cast<std::size_t>(hand - robot.arms().data())].solve(T * T_object_tcp, ik_request).solutions;
        const auto nearest =
            std::min_element(solutions.begin(), solutions.end(), [&](const Config& x, const Config& y) {
              return (x - path.back()).squaredNorm() < (y - path.back()).squaredNorm();
            });
        if (nearest == solutions.end()) return {};
        for (int v : robot.armGroup(*hand).variables) q[v] = (*nearest)[v];
      }
      if ((q - path.back()).cwiseAbs().maxCoeff() > kBranchJump) return {};
      path.push_back(q);
    }
  }
  if ((l.to - path.back()).cwiseAbs().maxCoeff() > kBranchJump) return {};
  path.push_back(l.to);
  for (std::size_t k = 1; k < path.size(); ++k)
    if (!straightLineFree(world, data, path[k - 1], path[k], request, checks)) return {};
  return path;
}

// A carry between two places: first the object's own path up to the higher of the two lifted
// heights, across, and down (by IK, as the lift is), and where that is blocked, the chain's
// manifold searched by RRT-Connect.
std::vector<Config> ClosedChainEdgePlanner::Impl::carry(const Leg& l, const HandsKeepTheirPose& chain,
                                                        const MotionRequest& request, std::uint64_t seed,
                                                        double time_limit) {
  const auto [T0, T1] = objectAtEnds(l);
  geometry::Pose up = T0, over = T1;
  up.translation().z() = over.translation().z() = std::max(T0.translation().z(), T1.translation().z());
  std::vector<geometry::Pose> via{T0};
  for (const geometry::Pose& T : {up, over, T1})
    if ((T.translation() - via.back().translation()).norm() > 1e-6 || !T.linear().isApprox(via.back().linear()))
      via.push_back(T);
  if (std::vector<Config> path = follow(l, via, request); !path.empty()) return path;
  return onManifold(l, chain, request, seed, time_limit);
}

// The carry on the chain's manifold: RRT-Connect in OMPL's projected state space.
std::vector<Config> ClosedChainEdgePlanner::Impl::onManifold(const Leg& l, const HandsKeepTheirPose& chain,
                                                             const MotionRequest& request, std::uint64_t seed,
                                                             double time_limit) {
  const geometry::RobotModel& robot = world.robot();
  quietOnce();
  const auto dimension = static_cast<unsigned int>(variables.size());
  auto ambient = std::make_shared<ob::RealVectorStateSpace>(dimension);
  // Sampled near the carry's two ends (within kCarryReach of the box they span): a sample far
  // from the chain's manifold rarely projects onto it, and each try costs Newton's iterations.
  ob::RealVectorBounds bounds(dimension);
  for (unsigned int i = 0; i < dimension; ++i) {
    const int v = variables[i];
    bounds.setLow(i, std::max(robot.lowerLimits()[v], std::min(l.from[v], l.to[v]) - kCarryReach));
    bounds.setHigh(i, std::min(robot.upperLimits()[v], std::max(l.from[v], l.to[v]) + kCarryReach));
  }
  ambient->setBounds(bounds);
  auto samplers = std::make_shared<std::uint64_t>(0);
  ambient->setStateSamplerAllocator([seed, samplers](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, localSeed(seed, 200 + (*samplers)++));
  });
  // OMPL keeps the constraint by shared pointer; ours outlives the planning (a non-owning one).
  const ob::ConstraintPtr constraint(std::shared_ptr<void>(), const_cast<HandsKeepTheirPose*>(&chain));
  auto space = std::make_shared<ob::ProjectedStateSpace>(ambient, constraint);
  auto si = std::make_shared<ob::ConstrainedSpaceInformation>(space);
  si->setStateValidityChecker([&](const ob::State* s) {
    const auto& x = *s->as<ob::ConstrainedStateSpace::StateType>();
    ++checks;
    return robot.withinLimits(chain.full(x), 1e-9) &&
           !geometry::checkCollision(world, data, chain.full(x), request.objects).collision;
  });
  // The manifold walked in steps of 0.05 rad; motions checked every `resolution` of joint travel.
  space->setDelta(0.05);
  si->setStateValidityCheckingResolution(request.resolution / space->getMaximumExtent());
  si->setup();
  ob::ScopedState<> from(space), to(space);
  from->as<ob::ConstrainedStateSpace::StateType>()->copy(chain.moving(l.from));
  to->as<ob::ConstrainedStateSpace::StateType>()->copy(chain.moving(l.to));
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(from, to);
  auto planner = std::make_shared<og::RRTConnect>(si);
  planner->setRange(0.3);
  planner->setProblemDefinition(pdef);
  planner->setup();
  auto iterations = std::make_shared<int>(0);
  const ob::PlannerTerminationCondition counted([iterations] { return ++*iterations > kIterations; });
  const ob::PlannerStatus status =
      planner->solve(ob::plannerOrTerminationCondition(counted, ob::timedPlannerTerminationCondition(time_limit)));
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return {};
  auto& path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  SeededSimplifier simplifier(si, seed);
  for (int round = 0; round < 4; ++round) {
    const double before = path.length();
    simplifier.reduceVertices(path);
    simplifier.shortcutPath(path);
    if (path.length() > 0.95 * before) break;
  }
  path.interpolate();  // onto the manifold, delta apart
  std::vector<Config> out;
  for (std::size_t k = 0; k < path.getStateCount(); ++k)
    out.push_back(chain.full(*path.getState(k)->as<ob::ConstrainedStateSpace::StateType>()));
  out.front() = l.from;
  out.back() = l.to;
  return out;
}

// Points projected onto the chain are added between two that the straight segment joining them
// strains beyond the refinement's limits, until none does; then every segment is checked for
// collision at the request's resolution.
bool ClosedChainEdgePlanner::Impl::refine(std::vector<Config>& path, const HandsKeepTheirPose& chain,
                                          const MotionRequest& request) {
  const auto strained = [&](const Config& p, const Config& q) {
    for (double t : {0.25, 0.5, 0.75})
      if (!chain.error(p + t * (q - p)).within(kRefinePosition, kRefineAngle)) return true;
    return false;
  };
  std::vector<Config> out{path.front()};
  std::vector<Config> pending(path.rbegin(), path.rend() - 1);  // a stack: the next point last
  while (!pending.empty()) {
    const Config& q = pending.back();
    if (!strained(out.back(), q)) {
      out.push_back(q);
      pending.pop_back();
      continue;
    }
    if ((q - out.back()).cwiseAbs().maxCoeff() < 1e-4) return false;  // the chain bends too fast to follow
    Eigen::VectorXd x = chain.moving(0.5 * (out.back() + q));
    if (!chain.project(x)) return false;
    pending.push_back(chain.full(x));
  }
  for (std::size_t k = 1; k < out.size(); ++k)
    if (!straightLineFree(world, data, out[k - 1], out[k], request, checks)) return false;
  path = std::move(out);
  return true;
}

bool ClosedChainEdgePlanner::Impl::planEdge(const ManipulationGraph& graph, Edge& e, std::uint64_t seed,
                                            double time_limit) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::vector<Config>> paths(e.legs.size());
  // The straight legs first: cheap, and where a carry fails most often.
  std::vector<std::size_t> order(e.legs.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_partition(order.begin(), order.end(), [&](std::size_t k) { return e.legs[k].straight; });
  for (std::size_t k : order) {
    const Leg& l = e.legs[k];
    const geometry::Pose T_a_b = graspsRelativePose(l.T_object_tcp, *l.T_object_other_tcp);
    const HandsKeepTheirPose chain(world.robot(), l.from, variables, arm(l.holder), arm(l.touching), T_a_b);
    MotionRequest request;
    request.resolution =
        l.object == LegObject::kHeld ? 0.5 * resolution : resolution;  // as MotionEdgePlanner's carries
    request.objects = objects.of(graph, l);
    request.variables = variables;
    const double used = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double limit = std::max(0.05, std::min(4 * edge_time_limit, time_limit - used));
    const auto [T0, T1] = objectAtEnds(l);
    std::vector<Config> path = l.straight ? follow(l, {T0, T1}, request) : carry(l, chain, request, seed + k, limit);
    if (path.empty() || !refine(path, chain, request)) return false;
    paths[k] = std::move(path);
  }
  e.paths = std::move(paths);
  e.seconds = 0.0;
  for (std::size_t k = 0; k < e.legs.size(); ++k) e.seconds += legSeconds(e.legs[k], e.paths[k]);
  return true;
}

ClosedChainEdgePlanner::ClosedChainEdgePlanner(const geometry::CollisionWorld& world, const ObjectModel& object,
                                               double resolution, double edge_time_limit, EdgePlanner& others)
    : impl_(std::make_unique<Impl>(world, object, resolution, edge_time_limit)), others_(others) {}

ClosedChainEdgePlanner::~ClosedChainEdgePlanner() = default;

bool ClosedChainEdgePlanner::plan(const ManipulationGraph& graph, Edge& e, std::uint64_t seed, double time_limit) {
  if (e.kind != EdgeKind::kBimanualCarry) return others_.plan(graph, e, seed, time_limit);
  if (e.status != EdgeStatus::kUnknown) return e.status == EdgeStatus::kValid;
  const bool ok = impl_->planEdge(graph, e, seed, time_limit);
  e.status = ok ? EdgeStatus::kValid : EdgeStatus::kInvalid;
  return ok;
}

int ClosedChainEdgePlanner::collisionChecks() const { return impl_->checks + others_.collisionChecks(); }

}  // namespace cellplan::planning
