#include "planning/hand_model.h"

#include <algorithm>
#include <iterator>
#include <limits>

#include "geometry/errors.h"
#include "geometry/kinematics.h"

namespace cellplan::planning {

using geometry::Pose;

namespace {

// The hand: the last arm joint's child link and everything below it.
std::vector<geometry::LinkId> handLinks(const geometry::RobotModel& robot, const geometry::Arm& arm) {
  const geometry::JointGroup& group = robot.armGroup(arm);
  std::vector<geometry::LinkId> subtree{robot.joint(group.joints.back()).child};
  for (std::size_t k = 0; k < subtree.size(); ++k) {
    for (const auto& j : robot.joints()) {
      if (j.parent == subtree[k]) subtree.push_back(j.child);
    }
  }
  std::vector<geometry::LinkId> links;  // those with a body (not the TCP frame)
  std::copy_if(subtree.begin(), subtree.end(), std::back_inserter(links),
               [&](geometry::LinkId l) { return !robot.link(l).collision.empty(); });
  return links;
}

Eigen::VectorXd withOpening(const HandModel& hand, double opening) {
  Eigen::VectorXd q = hand.robot->neutralConfiguration();
  // The hand group's joint moves one finger by half the opening; mimic joints move the other.
  const auto& variables = hand.robot->groups()[*hand.arm->hand].variables;
  for (int v : variables) q[v] = 0.5 * opening;
  return q;
}

}  // namespace

std::vector<geometry::PlacedShape> HandModel::shapes(double opening) const {
  const Eigen::VectorXd q = withOpening(*this, opening);
  const Pose T_tcp = geometry::tcpPose(*robot, *arm, q);
  std::vector<geometry::PlacedShape> out;
  for (auto l : links) {
    const Pose T_tcp_link = T_tcp.inverse() * geometry::linkPose(*robot, l, q);
    for (const auto& s : robot->link(l).collision) out.push_back({s.geometry, T_tcp_link * s.pose});
  }
  return out;
}

HandModel handModel(const geometry::RobotModel& robot, const geometry::Arm& arm) {
  if (!arm.hand) throw geometry::InputError("arm '" + arm.name + "' has no hand group");
  HandModel hand;
  hand.robot = &robot;
  hand.arm = &arm;
  hand.links = handLinks(robot, arm);
  const int v = robot.groups()[*arm.hand].variables.front();
  hand.max_opening = 2.0 * robot.upperLimits()[v];
  // Pads: the box shapes of the fingers (links the hand's joints move), their extent in the TCP frame.
  const auto& hand_variables = robot.groups()[*arm.hand].variables;
  auto movedByHand = [&](const geometry::Joint& j) {
    const auto source = j.mimic ? robot.joint(j.mimic->source).variable : j.variable;
    return source && std::find(hand_variables.begin(), hand_variables.end(), *source) != hand_variables.end();
  };
  const Eigen::VectorXd q = withOpening(hand, 0.0);
  const Pose T_tcp = geometry::tcpPose(robot, arm, q);
  double z0 = std::numeric_limits<double>::infinity(), z1 = -z0, x0 = z0, x1 = -z0;
  for (auto l : hand.links) {
    const auto& parent = robot.link(l).parent_joint;
    if (!parent || !movedByHand(robot.joint(*parent))) continue;  // the palm
    const Pose T_tcp_link = T_tcp.inverse() * geometry::linkPose(robot, l, q);
    for (const auto& s : robot.link(l).collision) {
      const auto* box = std::get_if<geometry::Box>(&s.geometry);
      if (!box) continue;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner((c & 1 ? 0.5 : -0.5) * box->size.x(), (c & 2 ? 0.5 : -0.5) * box->size.y(),
                                     (c & 4 ? 0.5 : -0.5) * box->size.z());
        const Eigen::Vector3d p = T_tcp_link * (s.pose * corner);
        z0 = std::min(z0, p.z()), z1 = std::max(z1, p.z()), x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
      }
    }
  }
  if (!(z1 > z0)) throw geometry::InputError("arm '" + arm.name + "': the fingers have no box-shaped pads");
  hand.pad_z_min = z0, hand.pad_z_max = z1, hand.pad_x_min = x0, hand.pad_x_max = x1;
  return hand;
}

}  // namespace cellplan::planning
