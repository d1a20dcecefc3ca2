#include "geometry/robot_model.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <iomanip>
#include <limits>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "geometry/errors.h"

namespace cellplan::geometry {
namespace {

[[noreturn]] void fail(const RobotDescription& d, const std::string& what) {
  throw InputError(d.source.string() + ": " + what);
}

bool isContinuous(const Joint& j) { return j.type == JointType::kContinuous; }

}  // namespace

std::string_view toString(JointType type) {
  switch (type) {
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
    case JointType::kFixed:
      return "fixed";
  }
  return "?";
}

std::string_view toString(SelfCollisionReason reason) {
  switch (reason) {
    case SelfCollisionReason::kAdjacent:
      return "adjacent";
    case SelfCollisionReason::kAlways:
      return "always";
    case SelfCollisionReason::kNever:
      return "never";
  }
  return "?";
}

RobotModel::RobotModel(RobotDescription description) : description_(std::move(description)) {
  const RobotDescription& d = description_;
  std::unordered_map<std::string, LinkId> link_ids;
  for (const auto& l : d.links) {
    const LinkId id(static_cast<std::uint32_t>(links_.size()));
    if (!link_ids.emplace(l.name, id).second) fail(d, "link '" + l.name + "' is defined twice");
    links_.push_back(Link{l.name, std::nullopt, l.collision});
  }
  auto linkId = [&](const std::string& name, const std::string& where) {
    auto it = link_ids.find(name);
    if (it == link_ids.end()) fail(d, where + ": unknown link '" + name + "'");
    return it->second;
  };

  std::unordered_map<std::string, JointId> joint_ids;
  for (const auto& j : d.joints) {
    const std::string where = "joint '" + j.name + "'";
    const JointId id(static_cast<std::uint32_t>(joints_.size()));
    if (!joint_ids.emplace(j.name, id).second) fail(d, where + " is defined twice");
    Joint joint{
        j.name,       j.type,      linkId(j.parent, where), linkId(j.child, where), j.T_parent_joint, j.axis, j.limits,
        std::nullopt, std::nullopt};
    if (joint.moves()) {
      if (!(joint.axis.norm() > 1e-9)) fail(d, where + ": axis is zero");
      joint.axis.normalize();
      if (!(joint.limits.velocity > 0.0)) fail(d, where + ": no velocity limit (<limit velocity=...>)");
      if (joint.type == JointType::kContinuous) {
        joint.limits.lower = -std::numeric_limits<double>::infinity();
        joint.limits.upper = std::numeric_limits<double>::infinity();
      } else if (!(joint.limits.lower <= joint.limits.upper)) {
        fail(d, where + ": lower limit " + std::to_string(joint.limits.lower) + " is above upper limit " +
                    std::to_string(joint.limits.upper));
      }
    }
    Link& child = links_[joint.child.index()];
    if (child.parent_joint) fail(d, where + ": link '" + child.name + "' already has a parent joint");
    child.parent_joint = id;
    joints_.push_back(std::move(joint));
  }
  for (std::size_t i = 0; i < d.joints.size(); ++i) {
    if (!d.joints[i].mimic) continue;
    const auto& m = *d.joints[i].mimic;
    auto it = joint_ids.find(m.source);
    if (it == joint_ids.end()) fail(d, "joint '" + d.joints[i].name + "': mimics unknown joint '" + m.source + "'");
    if (d.joints[it->second.index()].mimic || !joints_[it->second.index()].moves()) {
      fail(d, "joint '" + d.joints[i].name + "': mimics '" + m.source + "', which is fixed or a mimic itself");
    }
    joints_[i].mimic = Joint::Mimic{it->second, m.multiplier, m.offset};
  }

  // Root and tree order: exactly one link without a parent, and every link reachable from it.
  std::vector<LinkId> roots;
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (!links_[i].parent_joint) roots.emplace_back(static_cast<std::uint32_t>(i));
  }
  if (roots.size() != 1) fail(d, "the robot must have exactly one root link, found " + std::to_string(roots.size()));
  root_ = roots.front();
  std::vector<std::vector<JointId>> child_joints(links_.size());
  for (std::size_t i = 0; i < joints_.size(); ++i) child_joints[joints_[i].parent.index()].emplace_back(i);
  std::deque<LinkId> queue{root_};
  while (!queue.empty()) {
    const LinkId l = queue.front();
    queue.pop_front();
    for (JointId j : child_joints[l.index()]) {
      tree_order_.push_back(j);
      queue.push_back(joints_[j.index()].child);
    }
  }
  if (tree_order_.size() != joints_.size()) fail(d, "the joints form a cycle");

  // Configuration variables: grouped joints first, in group order, then the rest in tree order.
  auto addVariable = [&](JointId j) {
    Joint& joint = joints_[j.index()];
    if (!joint.moves() || joint.mimic || joint.variable) return;
    joint.variable = static_cast<int>(variable_joints_.size());
    variable_joints_.push_back(j);
  };
  for (const auto& g : d.groups) {
    JointGroup group{g.name, {}, {}};
    for (const auto& name : g.joints) {
      auto it = joint_ids.find(name);
      if (it == joint_ids.end()) fail(d, "group '" + g.name + "': unknown joint '" + name + "'");
      if (joints_[it->second.index()].variable)
        fail(d, "group '" + g.name + "': joint '" + name + "' is in two groups");
      addVariable(it->second);
      if (!joints_[it->second.index()].variable) {
        fail(d, "group '" + g.name + "': joint '" + name + "' is fixed or a mimic joint");
      }
      group.joints.push_back(it->second);
      group.variables.push_back(*joints_[it->second.index()].variable);
    }
    groups_.push_back(std::move(group));
  }
  for (JointId j : tree_order_) addVariable(j);
  const auto n = static_cast<Eigen::Index>(variable_joints_.size());
  lower_.resize(n);
  upper_.resize(n);
  velocity_.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Joint& j = joints_[variable_joints_[static_cast<std::size_t>(i)].index()];
    lower_[i] = j.limits.lower;
    upper_[i] = j.limits.upper;
    velocity_[i] = j.limits.velocity;
  }

  for (const auto& a : d.arms) {
    const std::string where = "arm '" + a.name + "'";
    auto group = std::find_if(groups_.begin(), groups_.end(), [&](const JointGroup& g) { return g.name == a.group; });
    if (group == groups_.end()) fail(d, where + ": unknown group '" + a.group + "'");
    Arm arm{a.name, static_cast<std::size_t>(group - groups_.begin()), std::nullopt, linkId(a.tcp_link, where), {}, {}};
    if (!a.hand_group.empty()) {
      auto hand =
          std::find_if(groups_.begin(), groups_.end(), [&](const JointGroup& g) { return g.name == a.hand_group; });
      if (hand == groups_.end()) fail(d, where + ": unknown hand group '" + a.hand_group + "'");
      arm.hand = static_cast<std::size_t>(hand - groups_.begin());
    }
    for (LinkId l = arm.tcp; links_[l.index()].parent_joint;) {
      const JointId j = *links_[l.index()].parent_joint;
      arm.chain.push_back(j);
      l = joints_[j.index()].parent;
    }
    std::reverse(arm.chain.begin(), arm.chain.end());
    // The arm's joints must lie on the chain in their group order; moving joints before them are the base.
    std::size_t next = 0;
    for (JointId j : arm.chain) {
      const Joint& joint = joints_[j.index()];
      if (next < group->joints.size() && group->joints[next] == j) {
        ++next;
      } else if (joint.variable && next == 0) {
        arm.base_variables.push_back(*joint.variable);
      } else if (joint.variable) {
        fail(d, where + ": joint '" + joint.name + "' moves between the arm's joints but is not in group '" + a.group +
                    "'");
      }
    }
    if (next != group->joints.size()) {
      fail(d, where + ": the joints of group '" + a.group + "' are not on the chain to '" + a.tcp_link +
                  "' in shoulder-to-wrist order");
    }
    arms_.push_back(std::move(arm));
  }

  for (const auto& p : d.named_poses) {
    for (const auto& [joint_name, value] : p.joint_values) {
      auto it = joint_ids.find(joint_name);
      if (it == joint_ids.end()) fail(d, "named pose '" + p.name + "': unknown joint '" + joint_name + "'");
      const Joint& j = joints_[it->second.index()];
      if (!j.variable) fail(d, "named pose '" + p.name + "': joint '" + joint_name + "' is fixed or a mimic joint");
      if (value < j.limits.lower - 1e-9 || value > j.limits.upper + 1e-9) {
        fail(d, "named pose '" + p.name + "': " + joint_name + " = " + std::to_string(value) + " is outside [" +
                    std::to_string(j.limits.lower) + ", " + std::to_string(j.limits.upper) + "]");
      }
    }
  }

  allowed_collision_.assign(links_.size() * links_.size(), false);
  for (const auto& a : d.allowed_collisions) {
    const LinkId la = linkId(a.link_a, "allowed collision");
    const LinkId lb = linkId(a.link_b, "allowed collision");
    allowed_collision_[la.index() * links_.size() + lb.index()] = true;
    allowed_collision_[lb.index() * links_.size() + la.index()] = true;
  }
}

Eigen::VectorXd groupValues(const JointGroup& group, const Eigen::VectorXd& q) {
  Eigen::VectorXd values(static_cast<Eigen::Index>(group.variables.size()));
  for (std::size_t i = 0; i < group.variables.size(); ++i) values[static_cast<Eigen::Index>(i)] = q[group.variables[i]];
  return values;
}

void setGroupValues(const JointGroup& group, const Eigen::VectorXd& values, Eigen::VectorXd& q) {
  for (std::size_t i = 0; i < group.variables.size(); ++i) q[group.variables[i]] = values[static_cast<Eigen::Index>(i)];
}

std::optional<LinkId> RobotModel::findLink(std::string_view name) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == name) return LinkId(static_cast<std::uint32_t>(i));
  }
  return std::nullopt;
}

std::optional<JointId> RobotModel::findJoint(std::string_view name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == name) return JointId(static_cast<std::uint32_t>(i));
  }
  return std::nullopt;
}

LinkId RobotModel::linkNamed(std::string_view name) const {
  if (auto id = findLink(name)) return *id;
  throw InputError("robot '" + this->name() + "' has no link '" + std::string(name) + "'");
}

JointId RobotModel::jointNamed(std::string_view name) const {
  if (auto id = findJoint(name)) return *id;
  throw InputError("robot '" + this->name() + "' has no joint '" + std::string(name) + "'");
}

bool RobotModel::withinLimits(const Eigen::VectorXd& q, double tolerance) const {
  return !limitViolation(q, tolerance).has_value();
}

std::optional<std::string> RobotModel::limitViolation(const Eigen::VectorXd& q, double tolerance) const {
  if (q.size() != variableCount()) {
    return "configuration has " + std::to_string(q.size()) + " values, the robot " + std::to_string(variableCount());
  }
  for (int i = 0; i < variableCount(); ++i) {
    if (!(q[i] >= lower_[i] - tolerance && q[i] <= upper_[i] + tolerance)) {
      // The overshoot said as such: a value a hair past a limit prints as the limit itself.
      std::ostringstream what;
      what << variableName(i) << " = " << std::setprecision(9) << q[i] << " outside [" << lower_[i] << ", " << upper_[i]
           << "]";
      if (std::isfinite(q[i]))
        what << ", " << std::setprecision(3) << std::abs(q[i] < lower_[i] ? lower_[i] - q[i] : q[i] - upper_[i])
             << (joint(variableJoint(i)).type == JointType::kPrismatic ? " m" : " rad") << " beyond";
      return what.str();
    }
  }
  return std::nullopt;
}

const JointGroup* RobotModel::findGroup(std::string_view name) const {
  for (const auto& g : groups_) {
    if (g.name == name) return &g;
  }
  return nullptr;
}

const JointGroup& RobotModel::groupNamed(std::string_view name) const {
  if (const JointGroup* g = findGroup(name)) return *g;
  throw InputError("robot '" + this->name() + "' has no joint group '" + std::string(name) + "'");
}

const Arm& RobotModel::armNamed(std::string_view name) const {
  for (const auto& a : arms_) {
    if (a.name == name) return a;
  }
  throw InputError("robot '" + this->name() + "' has no arm '" + std::string(name) + "'");
}

Eigen::VectorXd RobotModel::neutralConfiguration() const {
  return Eigen::VectorXd::Zero(variableCount()).cwiseMax(lower_).cwiseMin(upper_);
}

Eigen::VectorXd RobotModel::defaultConfiguration() const {
  for (const auto& p : description_.named_poses) {
    if (p.name == "initial") return namedPose(p.name);
  }
  return neutralConfiguration();
}

std::vector<std::string> RobotModel::namedPoseNames() const {
  std::vector<std::string> names;
  for (const auto& p : description_.named_poses) names.push_back(p.name);
  return names;
}

Eigen::VectorXd RobotModel::namedPose(std::string_view name) const {
  for (const auto& p : description_.named_poses) {
    if (p.name != name) continue;
    Eigen::VectorXd q = neutralConfiguration();
    for (const auto& [joint_name, value] : p.joint_values) q[*joint(jointNamed(joint_name)).variable] = value;
    return q;
  }
  throw InputError("robot '" + this->name() + "' has no named pose '" + std::string(name) + "'");
}

Eigen::VectorXd RobotModel::randomConfiguration(std::mt19937_64& rng) const {
  Eigen::VectorXd q(variableCount());
  for (int i = 0; i < variableCount(); ++i) {
    const bool unbounded = isContinuous(joint(variableJoint(i)));
    std::uniform_real_distribution<double> u(unbounded ? -std::numbers::pi : lower_[i],
                                             unbounded ? std::numbers::pi : upper_[i]);
    q[i] = u(rng);
  }
  return q;
}

}  // namespace cellplan::geometry
