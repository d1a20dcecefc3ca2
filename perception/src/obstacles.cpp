#include "perception/obstacles.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Partition_traits_2.h>
#include <CGAL/partition_2.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <list>
#include <numeric>

#include "geometry/convex_hull.h"
#include "geometry/errors.h"
#include "geometry/polygon2d.h"
#include "pcl_conversions.h"
#include "perception/cloud_ops.h"

namespace cellplan::perception {
namespace {

using geometry::Obstacle;
using geometry::TriangleMesh;
using Index = std::vector<std::size_t>;

Obstacle obstacle(const std::string& id, const std::string& kind, TriangleMesh mesh) {
  Obstacle o;
  o.id = id;
  o.kind = kind;
  o.mesh = std::make_shared<const TriangleMesh>(std::move(mesh));
  return o;
}

std::vector<Eigen::Vector3d> pointsOf(const PointCloud& cloud, const Index& idx) {
  std::vector<Eigen::Vector3d> p;
  p.reserve(idx.size());
  for (std::size_t i : idx) p.push_back(cloud.points[i].cast<double>());
  return p;
}

// The indexed points as a cloud of their own (index k there is idx[k] here).
PointCloud subsetOf(const PointCloud& cloud, const Index& idx) {
  PointCloud subset;
  subset.points.reserve(idx.size());
  for (std::size_t i : idx) subset.points.push_back(cloud.points[i]);
  subset.width = static_cast<int>(idx.size());
  return subset;
}

// Half-spaces n.p + d <= 0 of a convex hull's faces.
std::vector<Eigen::Vector4d> facePlanes(const TriangleMesh& hull) {
  std::vector<Eigen::Vector4d> planes;
  for (const Eigen::Vector3i& t : hull.triangles) {
    const Eigen::Vector3d a = hull.vertices[t[0]], b = hull.vertices[t[1]], c = hull.vertices[t[2]];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-12) continue;
    n.normalize();
    planes.emplace_back(n.x(), n.y(), n.z(), -n.dot(a));
  }
  return planes;
}

// How deep p lies inside the hull (negative outside).
double depthInside(const std::vector<Eigen::Vector4d>& planes, const Eigen::Vector3d& p) {
  double depth = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector4d& f : planes) depth = std::min(depth, -(f.head<3>().dot(p) + f[3]));
  return depth;
}

// The convex pieces of a support surface's polygon, each extruded below the plane into a slab.
// The polygon is first grown by `margin`: it is traced through the centres of its edge cells,
// which is the cautious outline for putting things down, and the generous one is what a
// collision model needs.
std::vector<TriangleMesh> surfaceSlabs(const geometry::SupportSurface& s, double thickness, double margin) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Traits = CGAL::Partition_traits_2<K>;
  const Eigen::Vector3d origin = s.polygon.front();
  const Eigen::Vector3d u = (s.polygon[1] - origin).normalized();
  const Eigen::Vector3d v = s.normal.cross(u);
  geometry::Polygon2d outline;
  for (const Eigen::Vector3d& p : s.polygon) outline.emplace_back(u.dot(p - origin), v.dot(p - origin));
  if (geometry::signedArea(outline) < 0) std::reverse(outline.begin(), outline.end());
  Traits::Polygon_2 polygon;
  for (const Eigen::Vector2d& p : geometry::offsetPolygon(outline, margin))
    polygon.push_back(Traits::Point_2(p.x(), p.y()));
  std::vector<std::vector<Eigen::Vector2d>> pieces;
  if (polygon.is_simple() && polygon.is_convex()) {
    pieces.emplace_back();
    for (const auto& p : polygon.vertices()) pieces.back().emplace_back(p.x(), p.y());
  } else if (polygon.is_simple()) {
    if (polygon.orientation() != CGAL::COUNTERCLOCKWISE) polygon.reverse_orientation();
    std::list<Traits::Polygon_2> parts;
    CGAL::approx_convex_partition_2(polygon.vertices_begin(), polygon.vertices_end(), std::back_inserter(parts));
    for (const auto& part : parts) {
      pieces.emplace_back();
      for (const auto& p : part.vertices()) pieces.back().emplace_back(p.x(), p.y());
    }
  } else {
    // A self-touching outline (rare after simplification): its convex hull is the safe slab.
    std::vector<Eigen::Vector2d> all;
    for (const auto& p : polygon.vertices()) all.emplace_back(p.x(), p.y());
    pieces.push_back(geometry::convexHull2d(all));
  }
  std::vector<TriangleMesh> slabs;
  for (const auto& piece : pieces) {
    std::vector<Eigen::Vector3d> corners;
    for (const Eigen::Vector2d& q : piece) {
      const Eigen::Vector3d top = origin + q.x() * u + q.y() * v;
      corners.push_back(top);
      corners.push_back(top - thickness * s.normal);
    }
    try {
      slabs.push_back(geometry::convexHull(corners));
    } catch (const geometry::InputError&) {  // a sliver piece spans no volume
    }
  }
  return slabs;
}

// Splits sorted 1-D coordinates where consecutive values are more than `gap` apart.
std::vector<Index> splitByGaps(const Index& idx, const std::vector<double>& coordinate, double gap) {
  Index order(idx.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return coordinate[a] < coordinate[b]; });
  std::vector<Index> pieces(1);
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (k > 0 && coordinate[order[k]] - coordinate[order[k - 1]] > gap) pieces.emplace_back();
    pieces.back().push_back(idx[order[k]]);
  }
  return pieces;
}

struct Decomposer {
  const PointCloud& cloud;
  const Eigen::Vector3d up;
  const Eigen::Vector3d viewpoint;
  const ObstacleOptions& o;

  // Walls: vertical planes found by RANSAC, each a box slab from its points' extent, at least
  // min_wall_thickness thick on the side away from the camera (a wall seen from one side).
  void walls(Index& rest, std::vector<TriangleMesh>& slabs) const {
    while (rest.size() >= static_cast<std::size_t>(o.min_cluster_points)) {
      auto pcl_cloud = toPcl(subsetOf(cloud, rest));
      pcl::SACSegmentation<pcl::PointXYZ> seg;
      seg.setModelType(pcl::SACMODEL_PARALLEL_PLANE);  // planes containing the up axis
      seg.setAxis(up.cast<float>());
      seg.setEpsAngle(10.0 * M_PI / 180.0);
      seg.setMethodType(pcl::SAC_RANSAC);
      seg.setDistanceThreshold(o.wall_tolerance);
      seg.setMaxIterations(200);
      seg.setInputCloud(pcl_cloud);
      pcl::PointIndices inliers;
      pcl::ModelCoefficients coefficients;
      seg.segment(inliers, coefficients);
      if (inliers.indices.size() < static_cast<std::size_t>(o.min_cluster_points) || coefficients.values.size() != 4)
        return;
      Eigen::Vector3d n(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
      n = (n - n.dot(up) * up).normalized();
      const Eigen::Vector3d a = up.cross(n);
      Index on;
      std::vector<char> used(rest.size(), 0);
      for (int k : inliers.indices)
        on.push_back(rest[static_cast<std::size_t>(k)]), used[static_cast<std::size_t>(k)] = 1;
      Index remaining;
      for (std::size_t k = 0; k < rest.size(); ++k)
        if (!used[k]) remaining.push_back(rest[k]);
      bool any = false;
      std::vector<double> along(on.size());
      for (std::size_t k = 0; k < on.size(); ++k) along[k] = a.dot(cloud.points[on[k]].cast<double>());
      for (const Index& piece : splitByGaps(on, along, o.cluster_tolerance)) {
        Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
        Eigen::Vector3d centre = Eigen::Vector3d::Zero();
        for (std::size_t i : piece) {
          const Eigen::Vector3d p = cloud.points[i].cast<double>();
          const Eigen::Vector3d c(a.dot(p), up.dot(p), n.dot(p));
          lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
          centre += p;
        }
        centre /= static_cast<double>(piece.size());
        if ((hi.x() - lo.x()) * (hi.y() - lo.y()) < o.min_wall_area ||
            piece.size() < static_cast<std::size_t>(o.min_cluster_points)) {
          remaining.insert(remaining.end(), piece.begin(), piece.end());
          continue;
        }
        if (hi.z() - lo.z() < o.min_wall_thickness) {
          if (n.dot(viewpoint - centre) > 0)
            lo.z() = hi.z() - o.min_wall_thickness;
          else
            hi.z() = lo.z() + o.min_wall_thickness;
        }
        std::vector<Eigen::Vector3d> corners;
        for (int c = 0; c < 8; ++c)
          corners.push_back((c & 1 ? hi.x() : lo.x()) * a + (c & 2 ? hi.y() : lo.y()) * up +
                            (c & 4 ? hi.z() : lo.z()) * n);
        slabs.push_back(geometry::convexHull(corners));
        any = true;
      }
      rest = std::move(remaining);
      if (!any) return;
    }
  }
};

// The share of a convex hull's inside, sampled on a grid, that some view saw to be empty.
double seenFreeShare(const TriangleMesh& hull, const FreeTest& seen_free) {
  const std::vector<Eigen::Vector4d> planes = facePlanes(hull);
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : hull.vertices) box.extend(v);
  const double step = std::max(0.005, std::cbrt(box.volume() / 1000.0));  // about a thousand samples
  std::size_t inside = 0, free = 0;
  for (double x = box.min().x() + step / 2; x < box.max().x(); x += step)
    for (double y = box.min().y() + step / 2; y < box.max().y(); y += step)
      for (double z = box.min().z() + step / 2; z < box.max().z(); z += step) {
        const Eigen::Vector3d p(x, y, z);
        if (depthInside(planes, p) < step / 2) continue;
        ++inside;
        free += seen_free(p);
      }
  return inside ? static_cast<double>(free) / static_cast<double>(inside) : 0.0;
}

// The polyhedron carried down to the highest support surface under it, unless views saw into the
// space between (sampled every 1 cm below its footprint's centre and corners).
TriangleMesh downToSupport(TriangleMesh mesh, const std::vector<FoundSurface>& surfaces, const Eigen::Vector3d& up,
                           const FreeTest& seen_free) {
  double bottom = std::numeric_limits<double>::infinity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : mesh.vertices) bottom = std::min(bottom, up.dot(v)), centre += v;
  centre /= static_cast<double>(mesh.vertices.size());
  const geometry::SupportSurface* below = nullptr;
  double below_height = -std::numeric_limits<double>::infinity();
  for (const FoundSurface& f : surfaces) {
    const geometry::SupportSurface& s = f.surface;
    const double t = -(s.normal.dot(centre) + s.offset) / s.normal.dot(up);  // along up from centre to the plane
    const Eigen::Vector3d foot = centre + t * up;
    const double h = up.dot(foot);
    if (h >= bottom - 0.002 || h <= below_height) continue;
    if (!s.covers(foot)) continue;
    below = &s, below_height = h;
  }
  if (!below || bottom - below_height < 0.005) return mesh;
  // Columns under the centre and towards each corner; most of them seen empty somewhere means
  // there is space under it (a shelf). A few may be: a thin wall's slab is wider than the wall.
  std::vector<Eigen::Vector3d> probes{centre};
  for (const Eigen::Vector3d& v : mesh.vertices) probes.push_back(centre + 0.8 * (v - centre));
  std::size_t free_columns = 0;
  for (Eigen::Vector3d p : probes) {
    p -= (up.dot(p) - bottom) * up;
    for (double h = bottom - 0.01; h > below_height + 0.005; h -= 0.01)
      if (seen_free(p - (bottom - h) * up)) {
        ++free_columns;
        break;
      }
  }
  if (2 * free_columns > probes.size()) return mesh;
  std::vector<Eigen::Vector3d> points = mesh.vertices;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    const double t = -(below->normal.dot(v) + below->offset) / below->normal.dot(up);
    points.push_back(v + t * up);
  }
  return geometry::convexHull(points);
}

}  // namespace

std::vector<Index> offSurfaceClusters(const PointCloud& cloud, const std::vector<FoundSurface>& surfaces,
                                      const ObstacleOptions& o) {
  std::vector<char> on_surface(cloud.size(), 0);
  for (const FoundSurface& s : surfaces)
    for (std::size_t i : s.inliers) on_surface[i] = 1;
  Index rest;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!on_surface[i] && cloud.points[i].allFinite()) rest.push_back(i);
  return euclideanClusters(cloud, rest, o.cluster_tolerance, o.min_cluster_points);
}

std::vector<Obstacle> buildObstacles(const PointCloud& cloud, const std::vector<FoundSurface>& surfaces,
                                     const Eigen::Vector3d& up, const Eigen::Vector3d& viewpoint,
                                     const ObstacleOptions& o, const FreeTest& seen_free) {
  return buildObstacles(cloud, surfaces, offSurfaceClusters(cloud, surfaces, o), up, viewpoint, o, seen_free);
}

std::vector<Obstacle> buildObstacles(const PointCloud& cloud, const std::vector<FoundSurface>& surfaces,
                                     const std::vector<Index>& clusters, const Eigen::Vector3d& up_in,
                                     const Eigen::Vector3d& viewpoint, const ObstacleOptions& o,
                                     const FreeTest& seen_free) {
  const Eigen::Vector3d up = up_in.normalized();
  std::vector<Obstacle> out;
  for (const FoundSurface& s : surfaces) {
    int piece = 0;
    for (TriangleMesh& slab : surfaceSlabs(s.surface, o.slab_thickness, o.slab_margin)) {
      std::string name = s.surface.id + "_slab";  // table_slab, table_slab_1, ...
      if (piece > 0) name += '_', name += std::to_string(piece);
      ++piece;
      out.push_back(obstacle(name, "support_slab", std::move(slab)));
    }
  }
  std::vector<int> cluster_of(cloud.size(), -1);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (std::size_t i : clusters[c]) cluster_of[i] = static_cast<int>(c);

  const Decomposer decomposer{cloud, up, viewpoint, o};
  int next_id = 0;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    TriangleMesh hull;
    try {
      hull = geometry::convexHull(pointsOf(cloud, clusters[c]));
    } catch (const geometry::InputError&) {
      continue;  // a flat patch spans no volume
    }
    // Does the hull swallow free space? The views say so, or points of other things deep inside.
    bool swallows = false;
    if (seen_free) {
      swallows = seenFreeShare(hull, seen_free) > o.swallow_share;
    } else {
      const std::vector<Eigen::Vector4d> planes = facePlanes(hull);
      Eigen::AlignedBox3d box;
      for (const Eigen::Vector3d& v : hull.vertices) box.extend(v);
      std::size_t swallowed = 0;
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (cluster_of[i] == static_cast<int>(c) || !cloud.points[i].allFinite()) continue;
        const Eigen::Vector3d p = cloud.points[i].cast<double>();
        if (box.contains(p) && depthInside(planes, p) > o.swallow_margin) ++swallowed;
      }
      swallows = swallowed >= static_cast<std::size_t>(o.min_cluster_points);
    }
    if (!swallows) {
      out.push_back(obstacle("obstacle_" + std::to_string(next_id++), "convex", std::move(hull)));
      continue;
    }
    Index remaining = clusters[c];
    std::vector<TriangleMesh> walls;
    decomposer.walls(remaining, walls);
    for (TriangleMesh& w : walls)
      out.push_back(obstacle("wall_" + std::to_string(next_id++), "wall_slab", std::move(w)));
    // What is left besides the walls: hulls again, each split finer while it still swallows space.
    const std::function<void(const Index&, double)> hulls = [&](const Index& points, double tolerance) {
      for (const Index& part : euclideanClusters(cloud, points, tolerance, o.min_cluster_points)) {
        TriangleMesh piece;
        try {
          piece = geometry::convexHull(pointsOf(cloud, part));
        } catch (const geometry::InputError&) {
          continue;
        }
        if (seen_free && tolerance > 0.006 && seenFreeShare(piece, seen_free) > o.swallow_share) {
          hulls(part, tolerance / 2);
          continue;
        }
        out.push_back(obstacle("obstacle_" + std::to_string(next_id++), "convex", std::move(piece)));
      }
    };
    hulls(remaining, o.cluster_tolerance);
  }
  if (seen_free) {
    for (Obstacle& obstacle : out) {
      obstacle.mesh = std::make_shared<const TriangleMesh>(downToSupport(*obstacle.mesh, surfaces, up, seen_free));
    }
  }
  return out;
}

}  // namespace cellplan::perception
