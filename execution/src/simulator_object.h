#pragma once
// hironx-sim's object: the one a plan handles (hironx-sim --plan), followed as the hands take
// it, carry it and let it go, from the executed joint angles alone (not from the plan's steps,
// so that it checks what the robot did, whoever commanded it).
//
// A hand takes hold when its fingers have closed, its TCP still meanwhile (within 1 mm) and
// inside the object's bounding box (grown by kGraspReach: the TCP lies between the fingertips,
// on or in the part held); it lets go when its fingers open. A hand that closes as its arm moves
// off, after a release, holds nothing. Held by one hand, the object moves with it. Held by both (a two-hand carry,
// or the moment of a hand-over), the hands' relative pose is the one they had when the second
// took hold, and it must stay so within planning::kChainPositionLimit and kChainAngleLimit
// (1 mm, 0.5 deg): beyond, the two arms would pull the object apart or drop it. A hand that lets
// go while no other holds it must leave it supported (planning/support_check.h) on a support
// surface of the scene, when the simulator has one: else the object falls, and that is a fault.
// Let go of where it is supported, it settles onto the surface's plane (it was within
// geometry::kContactTolerance of it), and that is where it rests: the pose hironx-sim reports
// (getObjectPose) as the outcome of the plan, measured from the executed motion.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "geometry/kinematics.h"
#include "geometry/pose.h"
#include "geometry/robot_model.h"
#include "geometry/scene.h"
#include "planning/object_model.h"
#include "planning/plan.h"

namespace cellplan::execution::sim {

class HeldObject {
 public:
  static constexpr double kGraspReach = 0.01;  // m around the object's box a TCP may lie and hold it

  // Throws InputError when the object's mesh cannot be read.
  HeldObject(const geometry::RobotModel& robot, const planning::Plan::Object& object, const Eigen::VectorXd& q,
             std::vector<geometry::SupportSurface> supports = {});

  struct Followed {
    std::vector<std::string> changes;     // "rarm's hand takes hold of tray_40cm", ... in words
    std::optional<std::string> strained;  // why, when both hands hold it and q strains it
    std::optional<std::string> dropped;   // why, when the last hand let go where nothing holds it up
  };
  // The robot has moved to q: hands that closed or opened take hold or let go, the object moves
  // with its hand.
  Followed follow(const Eigen::VectorXd& q);
  // Why q would strain the object, as both hands hold it now; nullopt when they do not or it does not.
  std::optional<std::string> strain(const Eigen::VectorXd& q);

  bool heldByBoth() const { return hands_[0].holding && hands_[1].holding; }
  const geometry::Pose& pose() const { return T_world_object_; }
  const std::string& name() const { return name_; }
  std::vector<std::string> heldBy() const;  // the arms whose hands hold it now
  // The support surface it rests on, let go of (settled onto its plane); empty while held, or
  // before any hand took it (where the plan says it starts: not yet observed).
  const std::string& restingOn() const { return resting_on_; }

 private:
  struct Hand {
    const geometry::Arm* arm = nullptr;
    int finger = -1;  // the finger joint's variable
    double last_finger = 0.0;
    Eigen::Vector3d last_tcp = Eigen::Vector3d::Zero();
    std::optional<Eigen::Vector3d> closing_from;  // where the TCP was when the fingers began to close
    bool holding = false;
    geometry::Pose T_tcp_object = geometry::Pose::Identity();
  };
  geometry::Pose tcp(const Hand& h) const { return kinematics_.linkPose(h.arm->tcp); }

  const geometry::RobotModel& robot_;
  geometry::KinematicsData kinematics_;
  std::string name_;
  planning::ObjectModel model_;
  std::vector<geometry::SupportSurface> supports_;
  Eigen::Vector3d box_min_, box_max_;  // the object's bounding box, in its frame
  geometry::Pose T_world_object_;
  std::array<Hand, 2> hands_;
  geometry::Pose T_first_second_ = geometry::Pose::Identity();  // while both hold it
  bool strain_told_ = false;                                    // the strain of now is told
  std::string resting_on_;
};

}  // namespace cellplan::execution::sim
