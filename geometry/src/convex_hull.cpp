#include "geometry/convex_hull.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <map>

#include "geometry/errors.h"

namespace cellplan::geometry {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

}  // namespace

TriangleMesh convexHull(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4)
    throw InputError("convex hull of " + std::to_string(points.size()) + " points: needs 4 or more");
  std::vector<Point> cgal_points;
  cgal_points.reserve(points.size());
  for (const auto& p : points) cgal_points.emplace_back(p.x(), p.y(), p.z());
  // CGAL's predicates are exact, so coplanar input is recognised rather than guessed.
  const Point* a = &cgal_points[0];
  const auto b = std::find_if(cgal_points.begin(), cgal_points.end(), [&](const Point& p) { return p != *a; });
  if (b == cgal_points.end()) throw InputError("convex hull: all points coincide");
  const auto c =
      std::find_if(cgal_points.begin(), cgal_points.end(), [&](const Point& p) { return !CGAL::collinear(*a, *b, p); });
  if (c == cgal_points.end()) throw InputError("convex hull: all points are collinear");
  const auto d = std::find_if(cgal_points.begin(), cgal_points.end(),
                              [&](const Point& p) { return !CGAL::coplanar(*a, *b, *c, p); });
  if (d == cgal_points.end()) throw InputError("convex hull: all points are coplanar (no volume)");

  SurfaceMesh hull;
  CGAL::convex_hull_3(cgal_points.begin(), cgal_points.end(), hull);
  TriangleMesh mesh;
  std::map<SurfaceMesh::Vertex_index, int> index;
  for (auto v : hull.vertices()) {
    index[v] = static_cast<int>(mesh.vertices.size());
    const Point& p = hull.point(v);
    mesh.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  for (auto f : hull.faces()) {
    Eigen::Vector3i t;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      if (k < 3) t[k] = index[v];
      ++k;
    }
    if (k == 3) mesh.triangles.push_back(t);  // convex_hull_3 triangulates every face
  }
  return mesh;
}

std::vector<Eigen::Vector2d> convexHull2d(std::vector<Eigen::Vector2d> points) {
  // Andrew's monotone chain.
  std::sort(points.begin(), points.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (const auto& p : points) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = points.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

}  // namespace cellplan::geometry
