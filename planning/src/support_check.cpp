#include "planning/support_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "geometry/convex_hull.h"
#include "geometry/polygon2d.h"

namespace cellplan::planning {
namespace {

std::string mm(double m) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << m * 1e3 << " mm";
  return s.str();
}

// The object on one surface: its contact face in the surface's plane coordinates, or why not.
SupportVerdict onSurface(const std::vector<Eigen::Vector3d>& hull, const Eigen::Vector3d& centre,
                         const geometry::SupportSurface& s, double tolerance, double& lowest) {
  SupportVerdict v{false, s.id, ""};
  lowest = std::numeric_limits<double>::infinity();
  for (const auto& p : hull) lowest = std::min(lowest, s.normal.dot(p) + s.offset);
  v.height = lowest;
  if (lowest > tolerance) return v.why = mm(lowest) + " above " + s.id + ": nothing holds it up", v;
  if (lowest < -tolerance) return v.why = mm(-lowest) + " into " + s.id, v;
  const geometry::Pose T = s.frameAt(Eigen::Vector3d::Zero(), 0.0).inverse();
  std::vector<Eigen::Vector2d> contact;
  for (const auto& p : hull)
    if (s.normal.dot(p) + s.offset <= lowest + tolerance) contact.push_back((T * p).head<2>());
  const geometry::Polygon2d surface = s.polygon2d();
  for (const auto& c : contact)
    if (!geometry::contains(surface, c)) return v.why = "its contact face overhangs the edge of " + s.id, v;
  const geometry::Polygon2d face = geometry::convexHull2d(contact);
  const Eigen::Vector2d over = (T * centre).head<2>();
  if (face.size() < 3 || !geometry::contains(face, over))
    return v.why = "on " + s.id + " but tilted onto an edge or corner: its centre of mass is not over its contact face",
           v;
  v.supported = true;
  return v;
}

}  // namespace

SupportVerdict supportAt(const ObjectModel& object, const geometry::Pose& T_world_object,
                         const std::vector<geometry::SupportSurface>& surfaces, double tolerance) {
  std::vector<Eigen::Vector3d> hull;
  for (const auto& p : object.hull.vertices) hull.push_back(T_world_object * p);
  const Eigen::Vector3d centre = T_world_object * object.mass.center_of_mass;
  // The answer of the surface it rests on; else of the nearest surface under its centre of mass,
  // else of the nearest at all.
  SupportVerdict best{false, "", "the scene has no support surface"};
  double best_distance = std::numeric_limits<double>::infinity();
  for (const auto& s : surfaces) {
    double lowest = 0.0;
    SupportVerdict v = onSurface(hull, centre, s, tolerance, lowest);
    if (v.supported) return v;
    const geometry::Pose T = s.frameAt(Eigen::Vector3d::Zero(), 0.0).inverse();
    const bool under = lowest > -tolerance && geometry::contains(s.polygon2d(), (T * centre).head<2>());
    const double distance = std::abs(lowest) + (under ? 0.0 : 1e3);
    if (distance < best_distance) best_distance = distance, best = std::move(v);
  }
  return best;
}

}  // namespace cellplan::planning
