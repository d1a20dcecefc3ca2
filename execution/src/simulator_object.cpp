#include "simulator_object.h"

#include <algorithm>
#include <sstream>

#include "planning/closed_chain.h"
#include "planning/object_model.h"
#include "planning/support_check.h"

namespace cellplan::execution::sim {
namespace {

// Finger motion smaller than this is no closing or opening (rad, or m for prismatic fingers).
constexpr double kFingerStill = 1e-6;
// A TCP that moved less than this while its fingers closed was still (m): a grasp closes a still hand.
constexpr double kTcpStill = 1e-3;

}  // namespace

namespace {

planning::ObjectModel modelOf(const planning::Plan::Object& object) {
  planning::ObjectOptions options;
  options.scale = object.scale;
  return planning::loadObject(object.mesh, options);
}

}  // namespace

HeldObject::HeldObject(const geometry::RobotModel& robot, const planning::Plan::Object& object,
                       const Eigen::VectorXd& q, std::vector<geometry::SupportSurface> supports)
    : robot_(robot),
      kinematics_(robot),
      model_(modelOf(object)),
      supports_(std::move(supports)),
      T_world_object_(object.initial) {
  const planning::ObjectModel& model = model_;
  name_ = model.name;
  box_min_ = box_max_ = model.hull.vertices.front();
  for (const Eigen::Vector3d& v : model.hull.vertices) box_min_ = box_min_.cwiseMin(v), box_max_ = box_max_.cwiseMax(v);
  for (std::size_t i = 0; i < hands_.size() && i < robot.arms().size(); ++i) {
    const geometry::Arm& arm = robot.arms()[i];
    if (!arm.hand) continue;
    hands_[i].arm = &arm;
    hands_[i].finger = robot.groups()[*arm.hand].variables.front();
    hands_[i].last_finger = q[hands_[i].finger];
  }
  geometry::forwardKinematics(robot_, q, kinematics_);
  for (Hand& h : hands_)
    if (h.arm) h.last_tcp = tcp(h).translation();
}

HeldObject::Followed HeldObject::follow(const Eigen::VectorXd& q) {
  Followed out;
  geometry::forwardKinematics(robot_, q, kinematics_);
  // Where the object is now: with the hand that held it before this step (the first, if both).
  for (const Hand& h : hands_) {
    if (!h.holding) continue;
    T_world_object_ = tcp(h) * h.T_tcp_object;
    break;
  }
  const bool both_before = heldByBoth();
  const bool held_before = std::any_of(hands_.begin(), hands_.end(), [](const Hand& h) { return h.holding; });
  for (Hand& h : hands_) {
    if (!h.arm) continue;
    const double finger = q[h.finger];
    const double moved = finger - h.last_finger;
    const Eigen::Vector3d tcp_at = tcp(h).translation();
    if (moved < -kFingerStill) {
      if (!h.closing_from) h.closing_from = h.last_tcp;  // the fingers begin to close
    } else if (h.closing_from) {
      // The fingers have closed: a grasp if the arm stayed still meanwhile, at the object.
      const Eigen::Vector3d at = T_world_object_.inverse() * tcp_at;
      const Eigen::Vector3d reach = Eigen::Vector3d::Constant(kGraspReach);
      const bool still = (tcp_at - *h.closing_from).norm() < kTcpStill;
      h.closing_from.reset();
      if (!h.holding && still && (at.array() >= (box_min_ - reach).array()).all() &&
          (at.array() <= (box_max_ + reach).array()).all()) {
        h.holding = true;
        h.T_tcp_object = tcp(h).inverse() * T_world_object_;
        out.changes.push_back("the " + h.arm->name + " hand takes hold of " + name_);
      }
    }
    if (h.holding && moved > kFingerStill) {
      h.holding = false;  // opening: it lets go, the object stays where it is (or in the other hand)
      out.changes.push_back("the " + h.arm->name + " hand lets go of " + name_);
    }
    h.last_finger = finger, h.last_tcp = tcp_at;
  }
  const bool held = std::any_of(hands_.begin(), hands_.end(), [](const Hand& h) { return h.holding; });
  if (held_before && !held && !supports_.empty()) {
    const planning::SupportVerdict rest =
        planning::supportAt(model_, T_world_object_, supports_, geometry::kContactTolerance);
    if (!rest.supported) {
      out.dropped = name_ + " is let go " + rest.why + ": it falls";
    } else {
      for (const geometry::SupportSurface& s : supports_)
        if (s.id == rest.surface) T_world_object_.pretranslate(-rest.height * s.normal);
      resting_on_ = rest.surface;
    }
  }
  if (held) resting_on_.clear();
  if (heldByBoth() && !both_before) T_first_second_ = tcp(hands_[0]).inverse() * tcp(hands_[1]);
  // A strain is told once: the robot stops on it, and stays strained until a motion relieves it.
  const std::optional<std::string> strained = heldByBoth() && both_before ? strain(q) : std::nullopt;
  if (strained && !strain_told_) out.strained = strained;
  strain_told_ = strained.has_value();
  return out;
}

std::vector<std::string> HeldObject::heldBy() const {
  std::vector<std::string> arms;
  for (const Hand& h : hands_)
    if (h.holding) arms.push_back(h.arm->name);
  return arms;
}

std::optional<std::string> HeldObject::strain(const Eigen::VectorXd& q) {
  if (!heldByBoth()) return std::nullopt;
  const planning::ChainError e = planning::chainError(
      T_first_second_, planning::handsRelativePose(robot_, kinematics_, q, *hands_[0].arm, *hands_[1].arm));
  if (e.within()) return std::nullopt;
  std::ostringstream why;
  why.precision(3);
  why << "both hands hold " << name_ << " but their relative pose strays " << e.position * 1e3 << " mm, "
      << e.angle * 180 / M_PI << " deg (at most " << planning::kChainPositionLimit * 1e3 << " mm, "
      << planning::kChainAngleLimit * 180 / M_PI << " deg)";
  return why.str();
}

}  // namespace cellplan::execution::sim
