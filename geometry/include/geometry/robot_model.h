#pragma once
// The robot's immutable description: links, joints, joint groups, arms, named poses and the pairs
// of links allowed to touch. Built once (from a URDF and a robot description file) and shared
// read-only by every computation; per-computation scratch lives in the *Data types beside the
// algorithms (kinematics.h, collision_world.h), as Pinocchio separates Model and Data.

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/ids.h"
#include "geometry/pose.h"
#include "geometry/shape.h"

namespace cellplan::geometry {

enum class JointType { kRevolute, kContinuous, kPrismatic, kFixed };
std::string_view toString(JointType type);

struct JointLimits {
  double lower = 0.0;     // rad or m
  double upper = 0.0;     // rad or m
  double velocity = 0.0;  // rad/s or m/s
  double effort = 0.0;
};

enum class SelfCollisionReason { kAdjacent, kAlways, kNever };
std::string_view toString(SelfCollisionReason reason);

// Plain data as read from files; RobotModel validates it.
struct RobotDescription {
  struct Link {
    std::string name;
    std::vector<PlacedShape> collision;  // in the link frame
  };
  struct Mimic {
    std::string source;
    double multiplier = 1.0;
    double offset = 0.0;
  };
  struct Joint {
    std::string name;
    JointType type = JointType::kFixed;
    std::string parent;
    std::string child;
    Pose T_parent_joint = Pose::Identity();
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
    JointLimits limits;
    std::optional<Mimic> mimic;
  };
  struct Group {
    std::string name;
    std::vector<std::string> joints;
  };
  struct Arm {
    std::string name;        // "right", "left"
    std::string group;       // the arm's joints, shoulder to wrist
    std::string tcp_link;    // tool frame between the fingertips, z along the approach
    std::string hand_group;  // the finger joint(s)
  };
  struct NamedPose {
    std::string name;
    std::map<std::string, double> joint_values;
  };
  struct AllowedCollision {
    std::string link_a;
    std::string link_b;
    SelfCollisionReason reason;
  };
  // The real controller, where the robot file says ("controller"): its servo cycle, at which a
  // motion pattern is played (hrpsys: 200 Hz on HiroNX and NEXTAGE OPEN), and how its hands
  // are commanded from the robot's Python console.
  enum class HandCalls { kWidth, kGripper };  // setHandWidth(hand, mm, s) | _hands.gripper_{r,l}_{open,close}()
  struct Controller {
    double cycle_s = 0.005;
    HandCalls hands = HandCalls::kWidth;
  };

  std::string name;
  std::filesystem::path source;  // the file the description came from, for messages
  std::vector<Link> links;
  std::vector<Joint> joints;
  std::vector<Group> groups;
  std::vector<Arm> arms;
  std::vector<NamedPose> named_poses;
  std::vector<AllowedCollision> allowed_collisions;
  std::optional<Controller> controller;  // none: not said (a bare URDF)
  // What the arms may carry ("payload"): one arm alone, and both together on one object (kg).
  struct Payload {
    double arm_kg = 0.0;
    double both_kg = 0.0;
  };
  std::optional<Payload> payload;  // none: not said; then no mass decides how many hands carry
  std::string urdf_fingerprint;    // of the URDF text, to tell a stale self-collision matrix
};

struct Link {
  std::string name;
  std::optional<JointId> parent_joint;  // none for the root
  std::vector<PlacedShape> collision;
};

struct Joint {
  struct Mimic {
    JointId source;
    double multiplier;
    double offset;
  };
  std::string name;
  JointType type;
  LinkId parent;
  LinkId child;
  Pose T_parent_joint;
  Eigen::Vector3d axis;  // unit, in the joint frame
  JointLimits limits;
  std::optional<int> variable;  // index into the configuration vector; none for fixed and mimic joints
  std::optional<Mimic> mimic;

  bool moves() const { return type != JointType::kFixed; }
};

struct JointGroup {
  std::string name;
  std::vector<JointId> joints;
  std::vector<int> variables;  // configuration indices of the group's joints, in group order
};

struct Arm {
  std::string name;
  std::size_t group;                // index into RobotModel::groups()
  std::optional<std::size_t> hand;  // index into RobotModel::groups()
  LinkId tcp;
  std::vector<JointId> chain;       // every joint from the root to the TCP link, root first
  std::vector<int> base_variables;  // moving joints on the chain before the arm's own (the chest)
};

// A group's values out of a full configuration, and back into one.
Eigen::VectorXd groupValues(const JointGroup& group, const Eigen::VectorXd& q);
void setGroupValues(const JointGroup& group, const Eigen::VectorXd& values, Eigen::VectorXd& q);

class RobotModel {
 public:
  // Validates the description; throws InputError naming the source file and the element.
  explicit RobotModel(RobotDescription description);

  const std::string& name() const { return description_.name; }
  const RobotDescription& description() const { return description_; }

  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  const Link& link(LinkId id) const { return links_[id.index()]; }
  const Joint& joint(JointId id) const { return joints_[id.index()]; }
  LinkId root() const { return root_; }
  // Joints with every parent before its children: the order forward kinematics walks.
  const std::vector<JointId>& treeOrder() const { return tree_order_; }

  std::optional<LinkId> findLink(std::string_view name) const;
  std::optional<JointId> findJoint(std::string_view name) const;
  LinkId linkNamed(std::string_view name) const;    // throws InputError if absent
  JointId jointNamed(std::string_view name) const;  // throws InputError if absent

  // The configuration vector q: one entry per moving, non-mimic joint. Group joints come first,
  // in group order (for HiroNX: torso, head, rarm, larm, hands, the controller's order).
  int variableCount() const { return static_cast<int>(variable_joints_.size()); }
  JointId variableJoint(int variable) const { return variable_joints_[static_cast<std::size_t>(variable)]; }
  const std::string& variableName(int variable) const { return joint(variableJoint(variable)).name; }
  const Eigen::VectorXd& lowerLimits() const { return lower_; }
  const Eigen::VectorXd& upperLimits() const { return upper_; }
  const Eigen::VectorXd& velocityLimits() const { return velocity_; }
  bool withinLimits(const Eigen::VectorXd& q, double tolerance = 0.0) const;
  // Names the first joint outside its limits, or nothing when q is within them.
  std::optional<std::string> limitViolation(const Eigen::VectorXd& q, double tolerance = 0.0) const;

  const std::vector<JointGroup>& groups() const { return groups_; }
  const JointGroup* findGroup(std::string_view name) const;
  const JointGroup& groupNamed(std::string_view name) const;  // throws InputError if absent
  const std::vector<Arm>& arms() const { return arms_; }
  const Arm& armNamed(std::string_view name) const;  // throws InputError if absent
  const JointGroup& armGroup(const Arm& arm) const { return groups_[arm.group]; }

  // Zero, moved into the limits where zero is outside them.
  Eigen::VectorXd neutralConfiguration() const;
  // Where the robot stands unless told otherwise: the named pose "initial" if it has one, else neutral.
  Eigen::VectorXd defaultConfiguration() const;
  std::vector<std::string> namedPoseNames() const;
  Eigen::VectorXd namedPose(std::string_view name) const;  // throws InputError if absent
  Eigen::VectorXd randomConfiguration(std::mt19937_64& rng) const;

  bool isSelfCollisionAllowed(LinkId a, LinkId b) const {
    return allowed_collision_[a.index() * links_.size() + b.index()];
  }

 private:
  RobotDescription description_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  LinkId root_{0};
  std::vector<JointId> tree_order_;
  std::vector<JointId> variable_joints_;
  Eigen::VectorXd lower_, upper_, velocity_;
  std::vector<JointGroup> groups_;
  std::vector<Arm> arms_;
  std::vector<bool> allowed_collision_;  // links x links, symmetric
};

}  // namespace cellplan::geometry
