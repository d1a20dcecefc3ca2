#include "execution/time_parameterization.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>

#include "geometry/errors.h"

namespace cellplan::execution {
namespace {

constexpr int kChecksPerSegment = 16;  // velocity samples per segment (acceleration: exact extremes)
constexpr int kStretchRounds = 30;

// Quintic Hermite basis with zero end accelerations: q(s) = p0 h0 + T v0 h1 + T v1 h4 + p1 h5.
struct Basis {
  double h0, h1, h4, h5;
};
Basis position(double s) {
  const double s3 = s * s * s, s4 = s3 * s, s5 = s4 * s;
  return {1 - 10 * s3 + 15 * s4 - 6 * s5, s - 6 * s3 + 8 * s4 - 3 * s5, -4 * s3 + 7 * s4 - 3 * s5,
          10 * s3 - 15 * s4 + 6 * s5};
}
Basis velocity(double s) {  // d/ds
  const double s2 = s * s, s3 = s2 * s, s4 = s3 * s;
  return {-30 * s2 + 60 * s3 - 30 * s4, 1 - 18 * s2 + 32 * s3 - 15 * s4, -12 * s2 + 28 * s3 - 15 * s4,
          30 * s2 - 60 * s3 + 30 * s4};
}
Basis acceleration(double s) {  // d2/ds2
  const double s2 = s * s, s3 = s2 * s;
  return {-60 * s + 180 * s2 - 120 * s3, -36 * s + 96 * s2 - 60 * s3, -24 * s + 84 * s2 - 60 * s3,
          60 * s - 180 * s2 + 120 * s3};
}

// Via-point velocities from the segment durations: the mean slope where both neighbours agree
// in sign, else zero; zero at both ends.
void viaVelocities(const std::vector<Eigen::VectorXd>& p, const std::vector<double>& T, Waypoints mode,
                   std::vector<Eigen::VectorXd>& v) {
  const std::size_t n = p.size();
  v.assign(n, Eigen::VectorXd::Zero(p.front().size()));
  if (mode == Waypoints::kStopAtEach) return;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (T[i - 1] <= 0 || T[i] <= 0) continue;
    const Eigen::VectorXd before = (p[i] - p[i - 1]) / T[i - 1], after = (p[i + 1] - p[i]) / T[i];
    for (Eigen::Index j = 0; j < before.size(); ++j) {
      v[i][j] = before[j] * after[j] > 0 ? 0.5 * (before[j] + after[j]) : 0.0;
    }
  }
}

// Acceleration of joint j on segment i at s, over T^2 (i.e. d2q/ds2).
double accelerationAt(const std::vector<Eigen::VectorXd>& p, const std::vector<Eigen::VectorXd>& v, double T,
                      std::size_t i, Eigen::Index j, double s) {
  const Basis ba = acceleration(s);
  return p[i][j] * ba.h0 + T * v[i][j] * ba.h1 + T * v[i + 1][j] * ba.h4 + p[i + 1][j] * ba.h5;
}

// How far segment i exceeds the limits: max of |qd| / vmax over samples and of sqrt(|qdd| / amax)
// at its exact extremes (the ends and where the jerk, a quadratic in s, is zero).
double excess(const std::vector<Eigen::VectorXd>& p, const std::vector<Eigen::VectorXd>& v,
              const std::vector<double>& T, std::size_t i, const TimingLimits& limits) {
  if (T[i] <= 0) return 0.0;
  double worst = 0.0;
  const double t = T[i];
  for (Eigen::Index j = 0; j < p[i].size(); ++j) {
    const double p0 = p[i][j], p1 = p[i + 1][j], m0 = t * v[i][j], m1 = t * v[i + 1][j];
    if (p0 == p1 && m0 == 0.0 && m1 == 0.0) continue;
    for (int k = 0; k <= kChecksPerSegment; ++k) {
      const Basis bv = velocity(double(k) / kChecksPerSegment);
      worst = std::max(worst, std::abs(p0 * bv.h0 + m0 * bv.h1 + m1 * bv.h4 + p1 * bv.h5) / t / limits.velocity[j]);
    }
    // Jerk d3q/ds3 = c0 + c1 s + c2 s^2 from the basis' third derivatives.
    const double c0 = -60 * p0 - 36 * m0 - 24 * m1 + 60 * p1;
    const double c1 = 360 * p0 + 192 * m0 + 168 * m1 - 360 * p1;
    const double c2 = -360 * p0 - 180 * m0 - 180 * m1 + 360 * p1;
    std::vector<double> extremes{0.0, 1.0};
    if (std::abs(c2) > 1e-15) {
      const double disc = c1 * c1 - 4 * c2 * c0;
      if (disc >= 0) {
        extremes.push_back((-c1 + std::sqrt(disc)) / (2 * c2));
        extremes.push_back((-c1 - std::sqrt(disc)) / (2 * c2));
      }
    } else if (std::abs(c1) > 1e-15) {
      extremes.push_back(-c0 / c1);
    }
    for (double s : extremes) {
      if (s < 0.0 || s > 1.0) continue;
      const double qdd = accelerationAt(p, v, t, i, j, s) / (t * t);
      worst = std::max(worst, std::sqrt(std::abs(qdd) / limits.acceleration[j]));
    }
  }
  return worst;
}

}  // namespace

TimingLimits timingLimits(const geometry::RobotModel& robot, const TimingOptions& options) {
  // A NaN would pass every comparison below and silently drop its cap: refused, whoever calls.
  for (const auto& [name, value, most] :
       {std::tuple{"safety factor", options.safety_factor, 1.0}, std::tuple{"max velocity", options.max_velocity, 1e3},
        std::tuple{"max acceleration", options.max_acceleration, 1e4},
        std::tuple{"prismatic acceleration", options.prismatic_acceleration, 1e3}}) {
    if (!std::isfinite(value) || value <= 0.0 || value > most) {
      std::ostringstream why;
      why << "timing: the " << name << " must be a number in (0, " << most << "], not " << value;
      throw geometry::InputError(why.str());
    }
  }
  // The factor applies to the caps that decide, after the conservative cap: on the real limits
  // alone it changed nothing wherever max_velocity was lower (0.5 x 3.0 rad/s is still above
  // 1.0). Velocities scale by f, accelerations by f^2: the same motion played f times as fast,
  // so every duration stretches by exactly 1/f (an acceleration scaled by f alone would leave
  // acceleration-bound segments only sqrt(1/f) longer).
  const double f = options.safety_factor;
  TimingLimits limits{robot.velocityLimits(), Eigen::VectorXd(robot.variableCount())};
  for (int v = 0; v < robot.variableCount(); ++v) {
    const bool prismatic = robot.joint(robot.variableJoint(v)).type == geometry::JointType::kPrismatic;
    if (!prismatic) limits.velocity[v] = std::min(limits.velocity[v], options.max_velocity);
    limits.velocity[v] *= f;
    limits.acceleration[v] = f * f * (prismatic ? options.prismatic_acceleration : options.max_acceleration);
  }
  return limits;
}

TimedPath parameterize(const std::vector<Eigen::VectorXd>& waypoints, const TimingLimits& limits,
                       Waypoints waypoint_mode) {
  if (waypoints.empty()) throw std::invalid_argument("time parameterisation of an empty path");
  for (const auto& w : waypoints) {
    if (w.size() != limits.velocity.size()) throw std::invalid_argument("waypoint size does not match the limits");
  }
  TimedPath path;
  path.points_ = waypoints;
  const std::size_t segments = waypoints.size() - 1;
  std::vector<double> T(segments);
  for (std::size_t i = 0; i < segments; ++i) {
    // At the velocity limit all the way: the least a segment can take.
    T[i] = ((waypoints[i + 1] - waypoints[i]).cwiseAbs().cwiseQuotient(limits.velocity)).maxCoeff();
  }
  for (int round = 0; round < kStretchRounds; ++round) {
    viaVelocities(path.points_, T, waypoint_mode, path.velocities_);
    bool within = true;
    for (std::size_t i = 0; i < segments; ++i) {
      const double e = excess(path.points_, path.velocities_, T, i, limits);
      if (e > 1.0) {
        T[i] *= std::min(e, 4.0) * 1.01;  // velocity scales as 1/T, acceleration as 1/T^2
        within = false;
      }
    }
    if (within) break;
    if (round + 1 == kStretchRounds) {
      // Not settled: stretch the whole path uniformly, which keeps every ratio and cannot fail.
      double worst = 0.0;
      for (std::size_t i = 0; i < segments; ++i)
        worst = std::max(worst, excess(path.points_, path.velocities_, T, i, limits));
      for (double& t : T) t *= std::max(1.0, worst) * 1.01;
      viaVelocities(path.points_, T, waypoint_mode, path.velocities_);
    }
  }
  if (segments == 0) path.velocities_.assign(1, Eigen::VectorXd::Zero(waypoints.front().size()));
  path.times_.assign(waypoints.size(), 0.0);
  for (std::size_t i = 0; i < segments; ++i) path.times_[i + 1] = path.times_[i] + T[i];
  return path;
}

void TimedPath::evaluate(double t, Eigen::VectorXd& q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) const {
  t = std::clamp(t, 0.0, duration());
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  std::size_t i = it == times_.begin() ? 0 : static_cast<std::size_t>(it - times_.begin()) - 1;
  if (i + 1 >= times_.size()) i = times_.size() >= 2 ? times_.size() - 2 : 0;
  if (times_.size() < 2 || times_[i + 1] - times_[i] <= 0.0) {
    q = points_[std::min(i + 1, points_.size() - 1)];
    if (qd) *qd = Eigen::VectorXd::Zero(q.size());
    if (qdd) *qdd = Eigen::VectorXd::Zero(q.size());
    return;
  }
  const double T = times_[i + 1] - times_[i], s = (t - times_[i]) / T;
  const Basis b = position(s);
  q = points_[i] * b.h0 + T * velocities_[i] * b.h1 + T * velocities_[i + 1] * b.h4 + points_[i + 1] * b.h5;
  if (qd) {
    const Basis bv = velocity(s);
    *qd =
        (points_[i] * bv.h0 + T * velocities_[i] * bv.h1 + T * velocities_[i + 1] * bv.h4 + points_[i + 1] * bv.h5) / T;
  }
  if (qdd) {
    const Basis ba = acceleration(s);
    *qdd = (points_[i] * ba.h0 + T * velocities_[i] * ba.h1 + T * velocities_[i + 1] * ba.h4 + points_[i + 1] * ba.h5) /
           (T * T);
  }
}

std::vector<std::pair<double, Eigen::VectorXd>> TimedPath::sample(double dt) const {
  std::vector<std::pair<double, Eigen::VectorXd>> out;
  Eigen::VectorXd q;
  const int n = std::max(1, static_cast<int>(std::ceil(duration() / dt)));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(duration(), k * dt);
    evaluate(t, q);
    out.emplace_back(t, q);
  }
  return out;
}

}  // namespace cellplan::execution
