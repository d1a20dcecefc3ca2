#pragma once
// Inverse kinematics of one arm: all distinct solutions within the joint limits for a TCP pose.
//
// Solves arms shaped like HiroNX's (checked at construction, from the model, no numbers built in):
// J0 about z, J1 about y through J0's origin, J2 about y, J3 about z passing through J4's origin,
// J4 about y, J5 about x, with J5 offset from J4 so the wrist is not spherical.
// Method: J4's origin (the wrist point W) lies on a circle around J5's axis, which the TCP pose
// fixes. For each point W on it the first three joints have up to four closed-form solutions
// (the elbow up/down, the shoulder front/back); J3 and J4 can then reach the wrist frame only
// where one scalar condition f(angle) = 0 holds. The roots of f over the circle are bracketed on
// a grid and refined, then J3, J4 and J5 follow in closed form. Each solution is checked by
// forward kinematics before it is returned.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/robot_model.h"

namespace cellplan::geometry {

struct IkRequest {
  // Configuration the chest (and every joint not in the arm) is taken from; empty: neutral.
  Eigen::VectorXd seed;
  // Let the chest turn: the seed's chest angle and its range sampled every chest_step are solved.
  bool free_chest = false;
  double chest_step = 0.05;  // rad
  // Samples of the wrist circle searched for roots. Two roots closer than 2 pi / circle_samples
  // on one branch can be missed; 64 finds all in the IK tests.
  int circle_samples = 64;
  double limit_tolerance = 1e-9;  // rad: solutions this far outside a limit are clamped in
};

enum class IkStatus { kSolved, kOutOfReach, kOutsideJointLimits, kOrientationUnreachable };
std::string_view toString(IkStatus status);

struct IkResult {
  IkStatus status = IkStatus::kOutOfReach;
  std::vector<Eigen::VectorXd> solutions;  // full configurations: the seed with the arm (and chest) set
  std::string reason;                      // why there is no solution, in words
  bool solved() const { return status == IkStatus::kSolved; }
};

class ArmIkSolver {
 public:
  // Throws InputError when the arm's kinematic structure is not one this solver handles.
  ArmIkSolver(const RobotModel& model, std::string_view arm_name);

  // T_root_tcp: the TCP pose in the root (WAIST) frame. Thread-safe: solve() is const and
  // keeps its scratch on the stack.
  IkResult solve(const Pose& T_root_tcp, const IkRequest& request = {}) const;

  const Arm& arm() const { return arm_; }

 private:
  struct Shoulder;
  struct WristPoint;
  struct Circle;
  struct SearchNotes {  // what the search saw, to say why it found nothing
    bool any_reachable = false;
    std::string limit;
  };
  bool shoulder(const Eigen::Vector3d& W, int branch, Shoulder& out) const;
  double condition(const WristPoint& point, int branch, bool& valid) const;
  void solveAtBase(const Pose& T_base_tcp, const Eigen::VectorXd& seed, const Pose& T_root_tcp,
                   const IkRequest& request, IkResult& result, SearchNotes& notes) const;
  std::vector<std::pair<double, double>> reachableArcs(const Circle& circle) const;
  void scanArc(const Circle& circle, double lo, double hi, const std::vector<WristPoint>& points, int branch,
               const Pose& T_base_5, const Eigen::VectorXd& seed, const Pose& T_root_tcp, const IkRequest& request,
               IkResult& result, SearchNotes& notes) const;
  void addSolution(const Circle& circle, double angle, int branch, const Pose& T_base_5, const Eigen::VectorXd& seed,
                   const Pose& T_root_tcp, const IkRequest& request, IkResult& result, SearchNotes& notes) const;

  const RobotModel& model_;
  const Arm& arm_;
  std::size_t j0_index_;  // position of J0 on arm_.chain
  std::vector<int> arm_variables_;
  Pose T_j0parent_j0_;           // J0's joint origin
  Eigen::Vector3d d2_, e_, d5_;  // J2 origin in J1; J4 origin in J2 (J3 at zero); J5 origin in J4
  Pose T_5_tcp_;
  double r_ = 0.0, cphi_ = 0.0, sphi_ = 0.0, k0_ = 0.0;  // |W|^2 / 2 = k0 + r cos(q2 - phi)
  double reach_min_ = 0.0, reach_max_ = 0.0;             // |W| range over J2's motion
};

}  // namespace cellplan::geometry
