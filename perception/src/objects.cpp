#include "perception/objects.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/convex_hull.h"
#include "geometry/errors.h"
#include "geometry/polygon2d.h"

namespace cellplan::perception {
namespace {

using Index = std::vector<std::size_t>;

// The highest support surface under a thing whose lowest point is `bottom` (along `up`), with
// its plane at most `gap` below that point (and not above it by more than `above`), and under one
// of `feet` (its centre, its lowest points: the surface's polygon stops at the shadow the thing
// casts, which may leave its centre over none): what it stands on. nullptr when none.
const FoundSurface* supportUnder(const std::vector<FoundSurface>& surfaces, const std::vector<Eigen::Vector3d>& feet,
                                 double bottom, const Eigen::Vector3d& up, double gap, double above) {
  const FoundSurface* best = nullptr;
  double best_height = -std::numeric_limits<double>::infinity();
  for (const FoundSurface& f : surfaces) {
    const geometry::SupportSurface& s = f.surface;
    const geometry::SurfaceCover cover(s);
    for (const Eigen::Vector3d& p : feet) {
      const double t = -(s.normal.dot(p) + s.offset) / s.normal.dot(up);  // along up from p to the plane
      const Eigen::Vector3d foot = p + t * up;
      const double h = up.dot(foot);
      if (h > bottom + above || h < bottom - gap || h <= best_height) break;  // the same plane for every foot
      if (!cover.covers(foot)) continue;
      best = &f, best_height = h;
      break;
    }
  }
  return best;
}

// The smallest-area rectangle around 2-D points (one of its sides lies along an edge of their
// hull): its centre, its x axis and its two edge lengths (x, then y).
struct Rectangle {
  Eigen::Vector2d centre, axis;
  double length = 0, width = 0;
};
Rectangle smallestRectangle(const std::vector<Eigen::Vector2d>& points) {
  const std::vector<Eigen::Vector2d> hull = geometry::convexHull2d(points);
  Rectangle best;
  double best_area = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d edge = hull[(i + 1) % hull.size()] - hull[i];
    if (edge.norm() < 1e-9) continue;
    const Eigen::Vector2d u = edge.normalized(), v(-u.y(), u.x());
    Eigen::AlignedBox2d box;
    for (const Eigen::Vector2d& q : hull) box.extend(Eigen::Vector2d(u.dot(q), v.dot(q)));
    const Eigen::Vector2d size = box.sizes();
    if (size.prod() >= best_area) continue;
    best_area = size.prod();
    const Eigen::Vector2d c = box.center();
    best = {c.x() * u + c.y() * v, u, size.x(), size.y()};
  }
  return best;
}

// Whether two convex polygons overlap or come within `margin` of each other (their distance is
// then that of a corner of one to the other's boundary).
bool convexNear(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b, double margin) {
  if (a.size() < 3 || b.size() < 3) return false;
  const auto near = [&](const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to) {
    return std::any_of(from.begin(), from.end(), [&](const Eigen::Vector2d& p) {
      return geometry::contains(to, p) || geometry::distanceToBoundary(to, p) <= margin;
    });
  };
  return near(a, b) || near(b, a);
}

}  // namespace

std::vector<geometry::PerceivedObject> findObjects(const PointCloud& cloud, const std::vector<FoundSurface>& surfaces,
                                                   const std::vector<Index>& clusters, const Eigen::Vector3d& up_in,
                                                   const ObjectCandidateOptions& o) {
  const Eigen::Vector3d up = up_in.normalized();
  const auto point = [&](std::size_t i) -> Eigen::Vector3d { return cloud.points[i].cast<double>(); };
  std::vector<geometry::PerceivedObject> out;
  std::vector<char> top_taken(surfaces.size(), 0);
  for (const Index& cluster : clusters) {
    if (cluster.size() < o.min_points) continue;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    double bottom = std::numeric_limits<double>::infinity();
    for (std::size_t i : cluster) centroid += point(i), bottom = std::min(bottom, up.dot(point(i)));
    centroid /= static_cast<double>(cluster.size());
    // Standing: its lowest seen point just over a support under its centre. The plane may lie a
    // plane tolerance above that point (the foot's points are the plane's noise).
    std::vector<Eigen::Vector3d> feet{centroid};
    for (std::size_t i : cluster)
      if (up.dot(point(i)) < bottom + 0.01) feet.push_back(point(i));
    const FoundSurface* support = supportUnder(surfaces, feet, bottom, up, o.standing_gap, 0.01);
    if (!support) continue;
    const geometry::SupportSurface& s = support->surface;
    // The object's frame on its support: z along the support's normal.
    const geometry::Pose T_world_plane = s.frameAt(centroid, 0.0);
    const geometry::Pose T_plane_world = T_world_plane.inverse();
    std::vector<Eigen::Vector2d> footprint;
    for (std::size_t i : cluster) footprint.push_back((T_plane_world * point(i)).head<2>());
    const std::vector<Eigen::Vector2d> sides = geometry::convexHull2d(footprint);
    if (sides.size() < 3) continue;  // a line of points: no footprint to stand on
    double cluster_top = 0;
    for (std::size_t i : cluster) cluster_top = std::max(cluster_top, (T_plane_world * point(i)).z());
    // Its tops: smaller surfaces over its support at the height its sides reach, touching their
    // footprint (seen from the front, a box is a face whose lid is a surface behind its top edge).
    Index points = cluster;
    geometry::PerceivedObject object;
    for (std::size_t k = 0; k < surfaces.size(); ++k) {
      const FoundSurface& f = surfaces[k];
      if (&f == support || top_taken[k] || f.inliers.empty()) continue;
      std::vector<Eigen::Vector2d> lid;
      double height = 0;
      for (const Eigen::Vector3d& q : f.surface.polygon) {
        const Eigen::Vector3d p = T_plane_world * q;
        lid.push_back(p.head<2>());
        height += p.z() / static_cast<double>(f.surface.polygon.size());
      }
      if (height < 0.01 || std::abs(height - cluster_top) > o.top_margin + 0.01) continue;
      if (!convexNear(sides, geometry::convexHull2d(lid), o.top_margin)) continue;
      top_taken[k] = 1;
      object.tops.push_back(f.surface.id);
      points.insert(points.end(), f.inliers.begin(), f.inliers.end());
    }
    // Its box, from all its points: the smallest rectangle of the footprint, from the support's
    // plane up to its highest point.
    footprint.clear();
    double top = 0;
    for (std::size_t i : points) {
      const Eigen::Vector3d q = T_plane_world * point(i);
      footprint.push_back(q.head<2>());
      top = std::max(top, q.z());
    }
    const Rectangle r = smallestRectangle(footprint);
    if (std::max({r.length, r.width, top}) > o.max_extent || top < 0.005 || r.width < 0.005) continue;
    geometry::Pose T_plane_object = geometry::Pose::Identity();
    T_plane_object.linear() << r.axis.x(), -r.axis.y(), 0, r.axis.y(), r.axis.x(), 0, 0, 0, 1;
    T_plane_object.translation() << r.centre, top / 2;
    object.pose = T_world_plane * T_plane_object;
    object.size = {r.length, r.width, top};
    // The mesh: its points and their footprint on the support, hulled, in its frame.
    const geometry::Pose T_object_world = object.pose.inverse();
    std::vector<Eigen::Vector3d> hull_points;
    hull_points.reserve(2 * points.size());
    Eigen::Vector3d all = Eigen::Vector3d::Zero();
    for (std::size_t i : points) {
      const Eigen::Vector3d q = T_object_world * point(i);
      all += point(i);
      hull_points.push_back(q);
      hull_points.emplace_back(q.x(), q.y(), -top / 2);
    }
    try {
      object.mesh = std::make_shared<const geometry::TriangleMesh>(geometry::convexHull(hull_points));
    } catch (const geometry::InputError&) {
      continue;  // no volume
    }
    object.points = points.size();
    object.centroid = all / static_cast<double>(points.size());
    object.support = s.id;
    out.push_back(std::move(object));
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.points > b.points; });
  for (std::size_t k = 0; k < out.size(); ++k) out[k].id = "object_" + std::to_string(k);
  return out;
}

}  // namespace cellplan::perception
