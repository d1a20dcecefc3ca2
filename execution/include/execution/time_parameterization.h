#pragma once
// Joint-space paths to smooth timed trajectories within velocity and acceleration limits.
//
// The waypoints are joined by quintic segments: position and velocity continuous, zero
// acceleration at every waypoint, at rest at both ends. Between two waypoints at rest this is the
// minimum-jerk (Hoff-Arbib) profile the HiroNX controller itself interpolates with; through a
// waypoint the path keeps moving (the velocity there is the mean of the two segments' when they
// agree in sign, zero otherwise). Segment durations start from the velocity limits and are
// stretched where the sampled velocity or acceleration exceeds a limit, until none does. All
// joints of a configuration share the time line, so both arms move synchronised.

#include <Eigen/Core>
#include <vector>

#include "geometry/robot_model.h"

namespace cellplan::execution {

struct TimingOptions {
  // On every cap below and on the robot's real velocity limits: velocities x f, accelerations
  // x f^2, so a plan takes 1/f times as long (the same motion, slower).
  double safety_factor = 1.0;
  double max_velocity = 1.0;            // rad/s cap for revolute joints: what these robots are run with
  double max_acceleration = 1.5;        // rad/s^2 for revolute joints
  double prismatic_acceleration = 0.5;  // m/s^2 for the fingers
};

struct TimingLimits {
  Eigen::VectorXd velocity;  // per configuration variable
  Eigen::VectorXd acceleration;
};
TimingLimits timingLimits(const geometry::RobotModel& robot, const TimingOptions& options = {});

enum class Waypoints { kStopAtEach, kPassThrough };

class TimedPath {
 public:
  TimedPath() = default;
  double duration() const { return times_.empty() ? 0.0 : times_.back(); }
  const std::vector<double>& waypointTimes() const { return times_; }
  const std::vector<Eigen::VectorXd>& waypoints() const { return points_; }
  // Position, velocity and acceleration at time t (clamped to [0, duration]).
  void evaluate(double t, Eigen::VectorXd& q, Eigen::VectorXd* qd = nullptr, Eigen::VectorXd* qdd = nullptr) const;
  // Samples every dt, plus the last point.
  std::vector<std::pair<double, Eigen::VectorXd>> sample(double dt) const;

 private:
  friend TimedPath parameterize(const std::vector<Eigen::VectorXd>&, const TimingLimits&, Waypoints);
  std::vector<Eigen::VectorXd> points_, velocities_;
  std::vector<double> times_;
};

// Throws std::invalid_argument for no waypoints or mismatched sizes. Repeated waypoints are
// allowed (a zero-length segment takes no time).
// kStopAtEach (the default) comes to rest at every waypoint, so the robot moves along exactly
// the straight joint-space segments the planner checked for collision; kPassThrough keeps moving
// through them (faster, but each joint's own curve leaves the checked segment between waypoints:
// measured on a plan of task 2, enough to touch a cage wall the segments clear).
TimedPath parameterize(const std::vector<Eigen::VectorXd>& waypoints, const TimingLimits& limits,
                       Waypoints waypoint_mode = Waypoints::kStopAtEach);

}  // namespace cellplan::execution
