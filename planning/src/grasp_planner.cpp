#include "planning/grasp_planner.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "geometry/collision_world.h"
#include "geometry/mesh_properties.h"
#include "geometry/polygon2d.h"

namespace cellplan::planning {

using geometry::Polygon2d;
using geometry::Pose;

geometry::Pose Grasp::flippedTcp() const {
  Pose T = T_object_tcp;
  T.linear() = T.linear() * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

namespace {

constexpr double kGridCell = 0.002;  // m: resolution of the contact-area estimate

Polygon2d project(const geometry::TriangleMesh& mesh, int triangle, const Eigen::Vector3d& u,
                  const Eigen::Vector3d& v) {
  Polygon2d p;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d& x = mesh.vertices[mesh.triangles[static_cast<std::size_t>(triangle)][k]];
    p.emplace_back(x.dot(u), x.dot(v));
  }
  return p;
}

bool inTriangle(const Polygon2d& t, const Eigen::Vector2d& p) {
  auto side = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  };
  const double d0 = side(t[0], t[1], p), d1 = side(t[1], t[2], p), d2 = side(t[2], t[0], p);
  return (d0 >= 0 && d1 >= 0 && d2 >= 0) || (d0 <= 0 && d1 <= 0 && d2 <= 0);
}

// Where two opposing patches overlap, seen along the closing axis, rasterised: cheap to build
// however many triangles the patches have, and cheap to ask how much of a finger pad lies on both.
class OverlapGrid {
 public:
  OverlapGrid(const std::vector<Polygon2d>& a, const std::vector<Polygon2d>& b) {
    Eigen::Vector2d lo_a, hi_a, lo_b, hi_b;
    bounds(a, lo_a, hi_a);
    bounds(b, lo_b, hi_b);
    lo_ = lo_a.cwiseMax(lo_b);
    const Eigen::Vector2d hi = hi_a.cwiseMin(hi_b);
    if ((hi.array() <= lo_.array()).any()) return;
    nx_ = std::max(1, static_cast<int>(std::ceil((hi.x() - lo_.x()) / kGridCell)));
    ny_ = std::max(1, static_cast<int>(std::ceil((hi.y() - lo_.y()) / kGridCell)));
    std::vector<char> on_a(static_cast<std::size_t>(nx_ * ny_), 0);
    cells_.assign(on_a.size(), false);
    rasterise(a, [&](std::size_t c) { on_a[c] = 1; });
    rasterise(b, [&](std::size_t c) { cells_[c] = on_a[c] != 0; });
  }
  double area() const {
    return kGridCell * kGridCell * static_cast<double>(std::count(cells_.begin(), cells_.end(), true));
  }
  Eigen::Vector2d lo() const { return lo_; }
  Eigen::Vector2d hi() const { return lo_ + kGridCell * Eigen::Vector2d(nx_, ny_); }
  bool covered(const Eigen::Vector2d& p) const {
    const int i = static_cast<int>(std::floor((p.x() - lo_.x()) / kGridCell));
    const int j = static_cast<int>(std::floor((p.y() - lo_.y()) / kGridCell));
    return i >= 0 && j >= 0 && i < nx_ && j < ny_ && cells_[static_cast<std::size_t>(i * ny_ + j)];
  }
  // Covered area inside the rectangle c + [z0, z1] d + [x0, x1] e (d, e orthonormal).
  double areaIn(const Eigen::Vector2d& c, const Eigen::Vector2d& d, const Eigen::Vector2d& e, double z0, double z1,
                double x0, double x1) const {
    std::size_t n = 0;
    for (double s = z0 + 0.5 * kGridCell; s < z1; s += kGridCell) {
      for (double t = x0 + 0.5 * kGridCell; t < x1; t += kGridCell) n += covered(c + s * d + t * e);
    }
    return kGridCell * kGridCell * static_cast<double>(n);
  }

 private:
  static void bounds(const std::vector<Polygon2d>& polygons, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
    lo = Eigen::Vector2d::Constant(1e9), hi = Eigen::Vector2d::Constant(-1e9);
    for (const auto& p : polygons) {
      for (const auto& x : p) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
    }
  }
  template <class Mark>
  void rasterise(const std::vector<Polygon2d>& triangles, Mark&& mark) const {
    for (const auto& t : triangles) {
      Eigen::Vector2d a = t[0].cwiseMin(t[1]).cwiseMin(t[2]), b = t[0].cwiseMax(t[1]).cwiseMax(t[2]);
      const int i0 = std::max(0, static_cast<int>((a.x() - lo_.x()) / kGridCell));
      const int i1 = std::min(nx_ - 1, static_cast<int>((b.x() - lo_.x()) / kGridCell));
      const int j0 = std::max(0, static_cast<int>((a.y() - lo_.y()) / kGridCell));
      const int j1 = std::min(ny_ - 1, static_cast<int>((b.y() - lo_.y()) / kGridCell));
      for (int i = i0; i <= i1; ++i) {
        for (int j = j0; j <= j1; ++j) {
          if (inTriangle(t, lo_ + kGridCell * Eigen::Vector2d(i + 0.5, j + 0.5)))
            mark(static_cast<std::size_t>(i * ny_ + j));
        }
      }
    }
  }
  Eigen::Vector2d lo_ = Eigen::Vector2d::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<bool> cells_;
};

// A patch pair seen along the closing axis: the plane (u, v) perpendicular to it.
struct PairView {
  Eigen::Vector3d axis, u, v;
  double mid;                                       // axis coordinate of the plane halfway between the patches
  double width;                                     // distance between them, along the axis through the origin
  std::vector<Polygon2d> triangles_a, triangles_b;  // the patches' triangles in (u, v)
  Eigen::Vector4d plane_a, plane_b;                 // the patches' planes: normal, offset

  // Where the line along the axis through (u, v) point c meets the two planes: their axis
  // coordinates. Patches need not be parallel (a hull of noisy points is not), so the width
  // between them is the one where the fingers close, not at the origin.
  std::pair<double, double> across(const Eigen::Vector2d& c) const {
    const Eigen::Vector3d p = c.x() * u + c.y() * v;
    const auto at = [&](const Eigen::Vector4d& plane) {
      return (plane.w() - plane.head<3>().dot(p)) / plane.head<3>().dot(axis);
    };
    return {at(plane_a), at(plane_b)};
  }
};

PairView view(const geometry::TriangleMesh& mesh, const geometry::Facet& a, const geometry::Facet& b) {
  PairView pv;
  pv.axis = (b.normal - a.normal).normalized();  // from patch a's side to patch b's
  pv.u = pv.axis.unitOrthogonal();
  pv.v = pv.axis.cross(pv.u);
  // Patch planes along the axis: where n.p = offset meets the axis line through the origin.
  const double ta = a.offset / a.normal.dot(pv.axis), tb = b.offset / b.normal.dot(pv.axis);
  pv.mid = 0.5 * (ta + tb);
  pv.width = tb - ta;
  pv.plane_a << a.normal, a.offset;
  pv.plane_b << b.normal, b.offset;
  for (int t : a.triangles) pv.triangles_a.push_back(project(mesh, t, pv.u, pv.v));
  for (int t : b.triangles) pv.triangles_b.push_back(project(mesh, t, pv.u, pv.v));
  return pv;
}

double deviation(const geometry::Facet& a, const geometry::Facet& b) {
  return std::acos(std::clamp(-a.normal.dot(b.normal), -1.0, 1.0));
}

// Patch pairs whose normals oppose within twice the friction cone (each contact within the cone
// about their bisector). Of the partners of a patch only the most nearly opposite (within 5
// degrees of the best) are kept: on a tessellated curve the others give the same grasps, worse.
std::vector<std::pair<std::size_t, std::size_t>> opposingPairs(const std::vector<geometry::Facet>& patches, double cone,
                                                               double min_area) {
  const double tie = 5.0 * std::numbers::pi / 180.0;
  std::vector<double> best(patches.size(), std::numbers::pi);
  for (std::size_t i = 0; i < patches.size(); ++i) {
    for (std::size_t j = 0; j < patches.size(); ++j) {
      if (i != j && patches[j].area >= min_area) best[i] = std::min(best[i], deviation(patches[i], patches[j]));
    }
  }
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < patches.size(); ++i) {
    for (std::size_t j = i + 1; j < patches.size(); ++j) {
      const double d = deviation(patches[i], patches[j]);
      if (patches[i].area < min_area || patches[j].area < min_area || d > 2.0 * cone) continue;
      if (d <= best[i] + tie || d <= best[j] + tie) pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

bool sameGrasp(const Grasp& a, const Pose& T, double width) {
  return std::abs(a.width - width) < 1e-3 && (a.T_object_tcp.translation() - T.translation()).norm() < 2e-3 &&
         geometry::rotationDistance(a.T_object_tcp.linear(), T.linear()) < 2.0 * std::numbers::pi / 180.0;
}

}  // namespace

GraspSet planGrasps(const ObjectModel& object, const HandModel& hand, const GraspRequest& request) {
  const geometry::TriangleMesh& mesh = *object.mesh;
  const std::vector<geometry::Facet> patches = geometry::planarFacets(mesh, request.patch_angle, 2e-3);
  const geometry::CollisionGeometry object_geometry = collisionGeometry(object);
  const geometry::CollisionGeometry hull_geometry = hullGeometry(object);
  // Clear of the convex hull is clear of the object, and for a hull of few vertices that test is
  // the fast one (GJK walks every vertex); only where the hull is hit does the mesh decide.
  const bool hull_first = object.hull.vertices.size() <= 64;
  auto hits = [&](const geometry::CollisionGeometry& hand_shapes, const Pose& T) {
    return (!hull_first || geometry::collide(hand_shapes, T, hull_geometry, Pose::Identity())) &&
           geometry::collide(hand_shapes, T, object_geometry, Pose::Identity());
  };
  const Eigen::Vector3d& com = object.mass.center_of_mass;
  const double size = object.extent.norm();
  const double pad_area = (hand.pad_z_max - hand.pad_z_min) * (hand.pad_x_max - hand.pad_x_min);
  GraspSet set;

  for (const auto& [i, j] : opposingPairs(patches, std::atan(request.friction), request.min_contact_area)) {
    const PairView pv = view(mesh, patches[i], patches[j]);
    const double open = pv.width + 2.0 * request.clearance;
    if (pv.width <= 0.0 || open > hand.max_opening) continue;
    const OverlapGrid grid(pv.triangles_a, pv.triangles_b);
    if (grid.area() < request.min_contact_area) continue;
    ++set.patch_pairs;

    const Eigen::Vector2d lo = grid.lo(), span = grid.hi() - grid.lo();
    const int nu = std::max(1, static_cast<int>(std::round(span.x() / request.center_spacing)));
    const int nv = std::max(1, static_cast<int>(std::round(span.y() / request.center_spacing)));
    for (int iu = 0; iu < nu; ++iu) {
      for (int iv = 0; iv < nv; ++iv) {
        const Eigen::Vector2d c = lo + Eigen::Vector2d((iu + 0.5) * span.x() / nu, (iv + 0.5) * span.y() / nv);
        if (!grid.covered(c)) continue;
        const auto [ta, tb] = pv.across(c);
        const double width = tb - ta;
        if (width <= 0.0 || width + 2.0 * request.clearance > hand.max_opening) continue;
        const geometry::CollisionGeometry closed(hand.shapes(width));
        const geometry::CollisionGeometry opened(hand.shapes(width + 2.0 * request.clearance));
        // Each finger a pad's reach further in: it must then touch the object, or the closed hand
        // does not hold it (a hull's faces are not the patch's mean plane everywhere under a pad).
        const auto finger = [&](double side) {
          std::vector<geometry::PlacedShape> shapes;
          for (const geometry::PlacedShape& p : hand.shapes(width - 2.0 * kPadReach))
            if (side * p.pose.translation().y() > 1e-4) shapes.push_back(p);
          return geometry::CollisionGeometry(std::move(shapes));
        };
        const geometry::CollisionGeometry finger_a = finger(-1.0), finger_b = finger(1.0);
        const Eigen::Vector3d center = c.x() * pv.u + c.y() * pv.v + 0.5 * (ta + tb) * pv.axis;
        for (int k = 0; k < request.approach_samples; ++k) {
          ++set.candidates;
          const double phi = 2.0 * std::numbers::pi * k / request.approach_samples;
          const Eigen::Vector2d d(std::cos(phi), std::sin(phi)), e(-d.y(), d.x());  // TCP x = y cross z, in the view
          const double contact = grid.areaIn(c, d, e, hand.pad_z_min, hand.pad_z_max, hand.pad_x_min, hand.pad_x_max);
          if (contact < request.min_contact_area) continue;

          Pose T = Pose::Identity();
          const Eigen::Vector3d z = d.x() * pv.u + d.y() * pv.v;
          T.linear() << pv.axis.cross(z), pv.axis, z;
          T.translation() = center;
          // Fingers at the contact faces, and the open hand at the grasp, halfway back and at the pre-grasp.
          if (hits(closed, T)) continue;
          if (!geometry::collide(finger_a, T, object_geometry, Pose::Identity()) ||
              !geometry::collide(finger_b, T, object_geometry, Pose::Identity()))
            continue;
          bool blocked = false;
          for (double back : {0.0, 0.5, 1.0}) {
            Pose T_back = T;
            T_back.translation() -= back * request.pre_grasp_offset * z;
            blocked = blocked || hits(opened, T_back);
          }
          if (blocked) continue;

          Grasp g;
          g.T_object_tcp = T;
          g.width = width;
          g.pre_grasp_offset = request.pre_grasp_offset;
          g.retreat_offset = request.pre_grasp_offset;
          g.contact_area = contact;
          g.com_distance = (center - com).norm();
          // Half for how much of the pads bear, half for how close to the centre of mass it holds
          // (less torque on the fingers while carrying).
          g.score = 0.5 * std::min(1.0, contact / pad_area) + 0.5 * std::max(0.0, 1.0 - g.com_distance / (0.5 * size));
          set.grasps.push_back(g);
        }
      }
    }
  }
  std::stable_sort(set.grasps.begin(), set.grasps.end(),
                   [](const Grasp& a, const Grasp& b) { return a.score > b.score; });
  // Patch pairs of a noisy or tessellated mesh can give one grasp twice (or its finger-swapped
  // twin): keep the better-scored one.
  std::vector<Grasp> unique;
  for (const auto& g : set.grasps) {
    const bool seen = std::any_of(unique.begin(), unique.end(), [&](const Grasp& u) {
      return sameGrasp(u, g.T_object_tcp, g.width) || sameGrasp(u, g.flippedTcp(), g.width);
    });
    if (!seen) unique.push_back(g);
    if (unique.size() == request.max_grasps) break;
  }
  set.grasps = std::move(unique);
  for (std::size_t i = 0; i < set.grasps.size(); ++i) set.grasps[i].id = static_cast<int>(i);
  return set;
}

}  // namespace cellplan::planning
