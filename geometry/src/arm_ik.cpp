#include "geometry/arm_ik.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/kinematics.h"

namespace cellplan::geometry {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kStructureTolerance = 1e-9;
// A returned solution reproduces the pose to this (m and rad); the root refinement reaches ~1e-12.
constexpr double kPoseTolerance = 1e-7;
constexpr double kDistinct = 1e-6;  // rad: solutions closer than this in every joint are one

bool isAxis(const Eigen::Vector3d& a, const Eigen::Vector3d& unit) { return (a - unit).norm() < kStructureTolerance; }

// Modified regula falsi (Illinois): brackets like bisection, converges superlinearly. Stops when
// the estimate moves less than 1e-14 rad (the pose then agrees to ~1e-14 m).
template <class F>
double refineRoot(F&& f, double a, double fa, double b, double fb) {
  int side = 0;
  double c = a, previous = b;
  for (int i = 0; i < 100 && std::abs(c - previous) > 1e-14; ++i) {
    previous = c;
    c = (a * fb - b * fa) / (fb - fa);
    bool valid = true;
    const double fc = f(c, valid);
    if (!valid || fc == 0.0) return c;
    if ((fc > 0) == (fb > 0)) {
      b = c;
      fb = fc;
      if (side == -1) fa *= 0.5;
      side = -1;
    } else {
      a = c;
      fa = fc;
      if (side == 1) fb *= 0.5;
      side = 1;
    }
  }
  return c;
}

// Golden-section search for the minimum of g on [a, b]; g is unimodal there.
template <class G>
double minimise(G&& g, double a, double b) {
  constexpr double kInvPhi = 0.6180339887498949;
  double c = b - kInvPhi * (b - a), d = a + kInvPhi * (b - a);
  double gc = g(c), gd = g(d);
  for (int i = 0; i < 60 && b - a > 1e-12; ++i) {
    if (gc < gd) {
      b = d, d = c, gd = gc;
      c = b - kInvPhi * (b - a), gc = g(c);
    } else {
      a = c, c = d, gc = gd;
      d = a + kInvPhi * (b - a), gd = g(d);
    }
  }
  return 0.5 * (a + b);
}

}  // namespace

std::string_view toString(IkStatus status) {
  switch (status) {
    case IkStatus::kSolved:
      return "solved";
    case IkStatus::kOutOfReach:
      return "out of reach";
    case IkStatus::kOutsideJointLimits:
      return "outside joint limits";
    case IkStatus::kOrientationUnreachable:
      return "orientation unreachable";
  }
  return "?";
}

struct ArmIkSolver::Shoulder {
  double c0, s0, c1, s1, c2, s2;
};

// The wrist circle: W(angle) = centre - r(angle), r perpendicular to J5's axis x4.
struct ArmIkSolver::WristPoint {
  Eigen::Vector3d W;   // J4's origin
  Eigen::Vector3d y4;  // J4 link's y axis there
  Eigen::Vector3d z4;
};

struct ArmIkSolver::Circle {
  Eigen::Vector3d center, n1, n2, x4;
  Eigen::Vector3d d5;  // J5's origin in J4's frame
  WristPoint point(double angle) const {
    WristPoint p;
    p.z4 = std::cos(angle) * n1 + std::sin(angle) * n2;
    p.y4 = p.z4.cross(x4);
    p.W = center - d5.y() * p.y4 - d5.z() * p.z4;
    return p;
  }
};

ArmIkSolver::ArmIkSolver(const RobotModel& model, std::string_view arm_name)
    : model_(model), arm_(model.armNamed(arm_name)) {
  const JointGroup& group = model.armGroup(arm_);
  auto unsupported = [&](const std::string& why) {
    throw InputError("arm '" + arm_.name + "' of robot '" + model.name() + "': " + why +
                     "; this IK solver needs axes z, y, y, z, y, x with J3's axis through J4");
  };
  if (group.joints.size() != 6) unsupported("has " + std::to_string(group.joints.size()) + " joints, not 6");
  arm_variables_ = group.variables;
  std::array<const Joint*, 6> J{};
  for (std::size_t i = 0; i < 6; ++i) {
    J[i] = &model.joint(group.joints[i]);
    if (J[i]->type != JointType::kRevolute && J[i]->type != JointType::kContinuous) {
      unsupported(J[i]->name + " is not revolute");
    }
    if (i > 0 && !J[i]->T_parent_joint.linear().isIdentity(kStructureTolerance)) {
      unsupported(J[i]->name + "'s origin is rotated");
    }
    if (i > 0 && J[i]->parent != J[i - 1]->child) unsupported(J[i]->name + " does not follow " + J[i - 1]->name);
  }
  const std::array<Eigen::Vector3d, 6> axes{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                            Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                                            Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX()};
  for (std::size_t i = 0; i < 6; ++i) {
    if (!isAxis(J[i]->axis, axes[i])) unsupported(J[i]->name + " has another axis");
  }
  if (J[1]->T_parent_joint.translation().norm() > kStructureTolerance) unsupported("J1 is offset from J0");
  const Eigen::Vector3d d4 = J[4]->T_parent_joint.translation();
  if (d4.head<2>().norm() > kStructureTolerance) unsupported("J3's axis misses J4's origin");

  j0_index_ =
      static_cast<std::size_t>(std::find(arm_.chain.begin(), arm_.chain.end(), group.joints[0]) - arm_.chain.begin());
  T_j0parent_j0_ = J[0]->T_parent_joint;
  d2_ = J[2]->T_parent_joint.translation();
  e_ = J[3]->T_parent_joint.translation() + d4;
  d5_ = J[5]->T_parent_joint.translation();
  if (d5_.tail<2>().norm() < 1e-6) unsupported("the wrist is spherical (J5's origin on J4's axis line)");
  T_5_tcp_ = Pose::Identity();
  for (std::size_t k = j0_index_ + 6; k < arm_.chain.size(); ++k) {
    const Joint& j = model.joint(arm_.chain[k]);
    if (j.moves()) unsupported(j.name + " moves between the wrist and the TCP");
    T_5_tcp_ = T_5_tcp_ * j.T_parent_joint;
  }
  // |W|^2 = |d2|^2 + |e|^2 + 2 d2y ey + 2 (A cos q2 + B sin q2) = 2 (k0 + r cos(q2 - phi)).
  const double A = d2_.x() * e_.x() + d2_.z() * e_.z();
  const double B = d2_.x() * e_.z() - d2_.z() * e_.x();
  r_ = std::hypot(A, B);
  cphi_ = A / r_;
  sphi_ = B / r_;
  k0_ = 0.5 * (d2_.squaredNorm() + e_.squaredNorm()) + d2_.y() * e_.y();
  reach_min_ = std::sqrt(std::max(0.0, 2.0 * (k0_ - r_)));
  reach_max_ = std::sqrt(2.0 * (k0_ + r_));
}

// Closed-form J0, J1, J2 placing the wrist point at W (J0's frame); branch bit 0: elbow, bit 1: shoulder.
bool ArmIkSolver::shoulder(const Eigen::Vector3d& W, int branch, Shoulder& s) const {
  double kappa = (0.5 * W.squaredNorm() - k0_) / r_;
  if (!(std::abs(kappa) <= 1.0 + 1e-12)) return false;
  kappa = std::clamp(kappa, -1.0, 1.0);  // the reachable arcs' ends sit at |kappa| = 1 up to rounding
  const double sin_delta = std::sqrt(1.0 - kappa * kappa) * ((branch & 1) ? -1.0 : 1.0);
  s.c2 = cphi_ * kappa - sphi_ * sin_delta;
  s.s2 = sphi_ * kappa + cphi_ * sin_delta;
  const Eigen::Vector3d u(d2_.x() + s.c2 * e_.x() + s.s2 * e_.z(), d2_.y() + e_.y(),
                          d2_.z() - s.s2 * e_.x() + s.c2 * e_.z());
  const double rho2 = W.x() * W.x() + W.y() * W.y();
  const double a2 = rho2 - u.y() * u.y();
  if (!(a2 >= 0.0) || rho2 < 1e-18) return false;
  const double a = std::sqrt(a2) * ((branch & 2) ? -1.0 : 1.0);
  s.c0 = (a * W.x() + u.y() * W.y()) / rho2;
  s.s0 = (a * W.y() - u.y() * W.x()) / rho2;
  const double m2 = u.x() * u.x() + u.z() * u.z();
  s.c1 = (a * u.x() + W.z() * u.z()) / m2;
  s.s1 = (a * u.z() - W.z() * u.x()) / m2;
  return true;
}

// f = z2 . y4: zero exactly where J3 (about z2) and J4 can turn link 2 into the wrist frame.
double ArmIkSolver::condition(const WristPoint& p, int branch, bool& valid) const {
  Shoulder s;
  valid = shoulder(p.W, branch, s);
  if (!valid) return 0.0;
  const double c12 = s.c1 * s.c2 - s.s1 * s.s2;
  const double s12 = s.s1 * s.c2 + s.c1 * s.s2;
  return s.c0 * s12 * p.y4.x() + s.s0 * s12 * p.y4.y() + c12 * p.y4.z();
}

// The arcs of the wrist circle where |W| is within the arm's reach, found in closed form:
// |W(angle)|^2 = P - 2 M cos(angle - psi). Sampling only these arcs finds roots on arcs far
// shorter than a sampling step (the arm near full stretch).
std::vector<std::pair<double, double>> ArmIkSolver::reachableArcs(const Circle& circle) const {
  const Eigen::Vector3d g1 = d5_.y() * circle.n1.cross(circle.x4) + d5_.z() * circle.n1;
  const Eigen::Vector3d g2 = d5_.y() * circle.n2.cross(circle.x4) + d5_.z() * circle.n2;
  const double P = circle.center.squaredNorm() + d5_.tail<2>().squaredNorm();
  const double a = circle.center.dot(g1), b = circle.center.dot(g2);
  const double M = std::hypot(a, b), psi = std::atan2(b, a);
  const double r_max2 = reach_max_ * reach_max_, r_min2 = reach_min_ * reach_min_;
  if (M < 1e-12) {
    if (P > r_max2 || P < r_min2) return {};
    return {{-std::numbers::pi, std::numbers::pi}};
  }
  // cos(angle - psi) >= t_far keeps |W| <= reach_max; <= t_near keeps |W| >= reach_min.
  const double t_far = (P - r_max2) / (2 * M), t_near = (P - r_min2) / (2 * M);
  if (t_far > 1.0 || t_near < -1.0) return {};
  const double outer = std::acos(std::clamp(t_far, -1.0, 1.0));
  const double inner = std::acos(std::clamp(t_near, -1.0, 1.0));
  if (inner >= outer) return {};
  if (inner == 0.0) return {{psi - outer, psi + outer}};
  return {{psi - outer, psi - inner}, {psi + inner, psi + outer}};
}

void ArmIkSolver::solveAtBase(const Pose& T_base_tcp, const Eigen::VectorXd& seed, const Pose& T_root_tcp,
                              const IkRequest& request, IkResult& result, SearchNotes& notes) const {
  const Pose T_base_5 = T_base_tcp * T_5_tcp_.inverse();
  Circle circle;
  circle.x4 = T_base_5.linear().col(0);
  circle.center = T_base_5.translation() - d5_.x() * circle.x4;
  circle.n1 = circle.x4.unitOrthogonal();
  circle.n2 = circle.x4.cross(circle.n1);
  circle.d5 = d5_;

  std::vector<WristPoint> points;
  for (const auto& [lo, hi] : reachableArcs(circle)) {
    notes.any_reachable = true;
    // The full circle's sampling density, and at least 16 samples on a short arc.
    const int n = std::max(16, static_cast<int>(std::ceil(std::max(8, request.circle_samples) * (hi - lo) / kTwoPi)));
    points.clear();
    for (int k = 0; k <= n; ++k) points.push_back(circle.point(lo + k * (hi - lo) / n));
    for (int branch = 0; branch < 4; ++branch) {
      scanArc(circle, lo, hi, points, branch, T_base_5, seed, T_root_tcp, request, result, notes);
    }
  }
}

void ArmIkSolver::scanArc(const Circle& circle, double lo, double hi, const std::vector<WristPoint>& points, int branch,
                          const Pose& T_base_5, const Eigen::VectorXd& seed, const Pose& T_root_tcp,
                          const IkRequest& request, IkResult& result, SearchNotes& notes) const {
  auto f = [&](double angle, bool& valid) { return condition(circle.point(angle), branch, valid); };
  struct Sample {
    double angle, value;
    bool valid, edge;  // edge: the branch ends here (an arc's end, or the shoulder's singular line)
  };
  const int n = static_cast<int>(points.size()) - 1;
  const bool arc_has_ends = hi - lo < kTwoPi - 1e-9;  // a full circle has no edge at its ends
  std::vector<Sample> samples;
  samples.reserve(points.size() + 4);
  for (int k = 0; k <= n; ++k) {
    Sample s{lo + k * (hi - lo) / n, 0.0, false, arc_has_ends && (k == 0 || k == n)};
    s.value = condition(points[static_cast<std::size_t>(k)], branch, s.valid);
    if (k > 0 && s.valid != samples.back().valid) {
      // Bisect for where the branch ends and keep that point as a sample of its own.
      double inside = s.valid ? s.angle : samples.back().angle;
      double outside = s.valid ? samples.back().angle : s.angle;
      for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (inside + outside);
        bool v = false;
        f(mid, v);
        (v ? inside : outside) = mid;
      }
      Sample edge{inside, 0.0, false, true};
      edge.value = f(inside, edge.valid);
      if (edge.valid) samples.push_back(edge);
    }
    samples.push_back(s);
  }

  auto add = [&](double a, double fa, double b, double fb) {
    if (a > b) std::swap(a, b), std::swap(fa, fb);
    addSolution(circle, refineRoot(f, a, fa, b, fb), branch, T_base_5, seed, T_root_tcp, request, result, notes);
  };
  // Near an edge f grows like the square root of the distance from it, so it can turn twice
  // before the next sample: that stretch is scanned on a grid dense at the edge.
  auto scanFromEdge = [&](const Sample& edge, const Sample& next) {
    constexpr int kEdgeSamples = 16;
    double t_prev = edge.angle, f_prev = edge.value;
    for (int i = 1; i <= kEdgeSamples; ++i) {
      const double u = double(i) / kEdgeSamples;
      const double t = edge.angle + (next.angle - edge.angle) * u * u;
      bool v = false;
      const double ft = i == kEdgeSamples ? next.value : f(t, v);
      if ((i == kEdgeSamples || v) && (f_prev <= 0.0) != (ft <= 0.0)) add(t_prev, f_prev, t, ft);
      t_prev = t, f_prev = ft;
    }
  };
  for (std::size_t k = 1; k < samples.size(); ++k) {
    const Sample& a = samples[k - 1];
    const Sample& b = samples[k];
    if (!a.valid || !b.valid) continue;
    if (a.edge || b.edge) {
      a.edge ? scanFromEdge(a, b) : scanFromEdge(b, a);
    } else if ((a.value <= 0.0) != (b.value <= 0.0)) {
      add(a.angle, a.value, b.angle, b.value);
    }
    if (k + 1 == samples.size() || !samples[k + 1].valid) continue;
    const Sample& c = samples[k + 1];
    const bool same_sign = (a.value <= 0.0) == (b.value <= 0.0) && (b.value <= 0.0) == (c.value <= 0.0);
    if (same_sign && std::abs(b.value) < std::abs(a.value) && std::abs(b.value) < std::abs(c.value)) {
      // |f| dips towards zero around b without a sign change: two roots may hide in the dip
      // (two solutions close together). Find the dip's bottom and bracket both sides.
      const double sign = b.value > 0.0 ? 1.0 : -1.0;
      const double bottom = minimise(
          [&](double angle) {
            bool v = false;
            const double value = f(angle, v);
            return v ? sign * value : std::numeric_limits<double>::infinity();
          },
          a.angle, c.angle);
      bool v = false;
      const double f_bottom = f(bottom, v);
      if (!v) continue;
      if (sign * f_bottom < 0.0) {
        add(a.angle, a.value, bottom, f_bottom);
        add(bottom, f_bottom, c.angle, c.value);
      } else if (std::abs(f_bottom) < 1e-12) {
        addSolution(circle, bottom, branch, T_base_5, seed, T_root_tcp, request, result, notes);  // a double root
      }
    }
  }
}

void ArmIkSolver::addSolution(const Circle& circle, double angle, int branch, const Pose& T_base_5,
                              const Eigen::VectorXd& seed, const Pose& T_root_tcp, const IkRequest& request,
                              IkResult& result, SearchNotes& notes) const {
  Shoulder s;
  const WristPoint p = circle.point(angle);
  if (!shoulder(p.W, branch, s)) return;
  Eigen::Matrix<double, 6, 1> q;
  q[0] = std::atan2(s.s0, s.c0);
  q[1] = std::atan2(s.s1, s.c1);
  q[2] = std::atan2(s.s2, s.c2);
  Eigen::Matrix3d R4;
  R4 << circle.x4, p.y4, p.z4;
  const Eigen::Matrix3d R2 =
      (Eigen::AngleAxisd(q[0], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(q[1] + q[2], Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  const Eigen::Matrix3d M = R2.transpose() * R4;  // = Rz(q3) Ry(q4)
  q[3] = std::atan2(-M(0, 1), M(1, 1));
  q[4] = std::atan2(-M(2, 0), M(2, 2));
  const Eigen::Matrix3d N = R4.transpose() * T_base_5.linear();  // = Rx(q5)
  q[5] = std::atan2(N(2, 1), N(1, 1));

  Eigen::VectorXd full = seed;
  for (int i = 0; i < 6; ++i) {
    const int v = arm_variables_[static_cast<std::size_t>(i)];
    const double lo = model_.lowerLimits()[v], hi = model_.upperLimits()[v];
    const double tol = request.limit_tolerance;
    // An angle is only known modulo 2 pi: take the representative inside the limits.
    const double candidates[] = {q[i], q[i] - kTwoPi, q[i] + kTwoPi};
    const double* inside = std::find_if(std::begin(candidates), std::end(candidates),
                                        [&](double c) { return c >= lo - tol && c <= hi + tol; });
    if (inside == std::end(candidates)) {
      std::ostringstream note;
      note << model_.variableName(v) << " = " << q[i] << " outside [" << lo << ", " << hi << "]";
      notes.limit = note.str();
      return;
    }
    full[v] = std::clamp(*inside, lo, hi);
  }
  const Pose T = tcpPose(model_, arm_, full);
  if ((T.translation() - T_root_tcp.translation()).norm() > kPoseTolerance ||
      rotationDistance(T.linear(), T_root_tcp.linear()) > kPoseTolerance) {
    return;  // a spurious root at a branch's edge
  }
  const bool duplicate = std::any_of(result.solutions.begin(), result.solutions.end(), [&](const auto& other) {
    return (other - full).cwiseAbs().maxCoeff() < kDistinct;
  });
  if (!duplicate) result.solutions.push_back(std::move(full));
}

IkResult ArmIkSolver::solve(const Pose& T_root_tcp, const IkRequest& request) const {
  Eigen::VectorXd seed = request.seed.size() == 0 ? model_.neutralConfiguration() : request.seed;
  if (seed.size() != model_.variableCount()) {
    throw std::invalid_argument("IK seed has " + std::to_string(seed.size()) + " values, robot '" + model_.name() +
                                "' has " + std::to_string(model_.variableCount()));
  }
  std::vector<double> chest_values{0.0};
  const bool sample_chest = request.free_chest && !arm_.base_variables.empty();
  if (sample_chest) {
    const int v = arm_.base_variables.front();
    const double lo = model_.lowerLimits()[v], hi = model_.upperLimits()[v];
    const int count = std::max(1, static_cast<int>(std::floor((hi - lo) / request.chest_step)) + 1);
    // The seed's own chest angle first, so a pose reachable without turning the chest is found.
    chest_values = {seed[v]};
    for (int i = 0; i < count; ++i)
      chest_values.push_back(lo + (hi - lo) * (count == 1 ? 0.5 : double(i) / (count - 1)));
  }

  IkResult result;
  SearchNotes notes;
  for (double chest : chest_values) {
    if (sample_chest) seed[arm_.base_variables.front()] = chest;
    Pose T_root_base = Pose::Identity();
    for (std::size_t k = 0; k < j0_index_; ++k) {
      const Joint& j = model_.joint(arm_.chain[k]);
      T_root_base = T_root_base * j.T_parent_joint * jointMotion(j, jointValue(model_, j, seed));
    }
    T_root_base = T_root_base * T_j0parent_j0_;
    solveAtBase(T_root_base.inverse() * T_root_tcp, seed, T_root_tcp, request, result, notes);
  }

  if (!result.solutions.empty()) {
    result.status = IkStatus::kSolved;
    return result;
  }
  std::ostringstream why;
  if (!notes.limit.empty()) {
    result.status = IkStatus::kOutsideJointLimits;
    why << "the pose is reachable only outside the joint limits (e.g. " << notes.limit << ")";
  } else if (notes.any_reachable) {
    result.status = IkStatus::kOrientationUnreachable;
    why << "the wrist can be placed but J3 and J4 cannot turn the hand into this orientation";
  } else {
    result.status = IkStatus::kOutOfReach;
    why << "no wrist position of this TCP pose is within the arm's reach (" << reach_min_ << " to " << reach_max_
        << " m from the shoulder)";
  }
  result.reason = why.str();
  return result;
}

}  // namespace cellplan::geometry
