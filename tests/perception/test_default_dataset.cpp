// Perception on the project's default recordings (datasets/recordings), whose true geometry is
// known: support surfaces against the true polygons, obstacle polyhedra against the true meshes.
// The recordings show the HiroNX, which perception removes as the application does (its robot
// filter, at the recording's joint_states.txt).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>

#include "geometry/file_io.h"
#include "geometry/mesh_io.h"
#include "perception/perceive.h"
#include "perception_test_support.h"
#include "test_support.h"

namespace cellplan::test {
namespace {

namespace fs = std::filesystem;
using geometry::TriangleMesh;

// Points closer than this to a polyhedron count as held by it: the fusion grid's edge, the
// resolution the reconstruction is made at.
constexpr double kTolerance = 0.005;

// Half-spaces of a convex mesh's faces; depth > 0 inside.
struct ConvexSolid {
  std::vector<Eigen::Vector4d> planes;
  Eigen::AlignedBox3d box;
  explicit ConvexSolid(const TriangleMesh& m) {
    for (const auto& t : m.triangles) {
      const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
      Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.norm() < 1e-12) continue;
      n.normalize();
      planes.emplace_back(n.x(), n.y(), n.z(), -n.dot(a));
    }
    for (const auto& v : m.vertices) box.extend(v);
  }
  double depth(const Eigen::Vector3d& p) const {
    double d = 1e9;
    for (const auto& f : planes) d = std::min(d, -(f.head<3>().dot(p) + f[3]));
    return d;
  }
};

std::vector<Eigen::Vector3d> sampleSurface(const TriangleMesh& m, double per_m2, std::mt19937& rng) {
  std::vector<Eigen::Vector3d> out;
  std::uniform_real_distribution<double> u(0, 1);
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const int n = static_cast<int>(std::ceil(area * per_m2));
    for (int k = 0; k < n; ++k) {
      double s = u(rng), r = u(rng);
      if (s + r > 1) s = 1 - s, r = 1 - r;
      out.push_back(a + s * (b - a) + r * (c - a));
    }
  }
  return out;
}

struct Truth {
  geometry::Scene scene;
  std::vector<std::pair<std::string, TriangleMesh>> solids;  // every true obstacle and object, in WAIST
};

Truth truthOf(const fs::path& dataset) {
  Truth t{geometry::readScene(dataset / "ground_truth/scene.json"), {}};
  for (const auto& o : t.scene.obstacles) t.solids.emplace_back(o.id, *o.mesh);
  const auto objects = nlohmann::json::parse(geometry::readTextFile(dataset / "ground_truth/objects.json"));
  for (const auto& o : objects.at("objects")) {
    TriangleMesh m = geometry::loadMesh(dataset / "ground_truth" / o.at("mesh").get<std::string>());
    const auto xyz = o.at("pose").at("xyz").get<std::vector<double>>(),
               rpy = o.at("pose").at("rpy").get<std::vector<double>>();
    const geometry::Pose T = geometry::poseFromXyzRpy({xyz[0], xyz[1], xyz[2]}, {rpy[0], rpy[1], rpy[2]});
    for (auto& v : m.vertices) v = T * v;
    t.solids.emplace_back("object " + o.at("mesh").get<std::string>(), std::move(m));
  }
  return t;
}

// The true surface points some frame of the recording saw: in its image, not behind what the
// depth reading there shows (within 1 cm).
std::vector<Eigen::Vector3d> seen(const perception::Dataset& d, const std::vector<perception::PointCloud>& frames,
                                  const std::vector<Eigen::Vector3d>& points) {
  const auto& k = d.camera->intrinsics;
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : points) {
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const Eigen::Vector3d q = d.frames[f].camera_pose->inverse() * p;
      if (q.z() <= 0) continue;
      const int c = static_cast<int>(std::lround(k.fx * q.x() / q.z() + k.cx)),
                r = static_cast<int>(std::lround(k.fy * q.y() / q.z() + k.cy));
      if (c < 0 || r < 0 || c >= k.width || r >= k.height) continue;
      const Eigen::Vector3f& reading = frames[f].points[static_cast<std::size_t>(r) * k.width + c];
      if (reading.allFinite() && std::abs(reading.z() - q.z()) < 0.01) {
        out.push_back(p);
        break;
      }
    }
  }
  return out;
}

// Intersection over union of the union of polygons `a` and polygon `b` on the plane z = const,
// rasterised at 2 mm.
double iou(const std::vector<geometry::Polygon2d>& a, const geometry::Polygon2d& b) {
  Eigen::AlignedBox2d box;
  for (const auto& polygon : a)
    for (const auto& p : polygon) box.extend(p);
  for (const auto& p : b) box.extend(p);
  std::size_t both = 0, either = 0;
  for (double x = box.min().x(); x <= box.max().x(); x += 0.002)
    for (double y = box.min().y(); y <= box.max().y(); y += 0.002) {
      const bool in_a = std::any_of(a.begin(), a.end(), [&](const auto& polygon) {
        return geometry::contains(polygon, {x, y});
      });
      const bool in_b = geometry::contains(b, {x, y});
      both += in_a && in_b;
      either += in_a || in_b;
    }
  return either ? static_cast<double>(both) / static_cast<double>(either) : 0.0;
}

geometry::Polygon2d xy(const std::vector<Eigen::Vector3d>& polygon) {
  geometry::Polygon2d out;
  for (const auto& p : polygon) out.push_back(p.head<2>());
  return out;
}

// What a surface that claims only observed support keeps of the truth: the true polygons run
// under the cells no view saw, which are left out. The table loses little (0.97-0.99); a box's
// floor loses the strips along the walls that hid it from every view of the sweep (0.82-0.86 on
// the left box, 0.93 on the tray, where claiming unseen strips gave over 0.9).
constexpr double kMinIou = 0.8;
perception::PerceivedCell perceiveWithoutTheRobot(const perception::Dataset& d) {
  perception::PerceptionOptions options;
  options.robot_filter.robot = hironx();
  return perception::perceive(d, options);
}

class DefaultDataset : public RecordingTest {};

// Each true support surface is found: the perceived surfaces at its height that overlap it (a
// surface cut where a hole no view saw lies inside it is several), together, cover it with an
// IoU of at least kMinIou, and no corner of theirs lies past its true edge.
TEST_P(DefaultDataset, SupportSurfacesMatchTheTruePolygons) {
  const Truth truth = truthOf(dir());
  const perception::PerceivedCell cell = perceiveWithoutTheRobot(perception::openDataset(dir()));
  EXPECT_EQ(cell.scene.frame, "WAIST");
  for (const auto& t : truth.scene.support_surfaces) {
    const geometry::Polygon2d truth_polygon = xy(t.polygon);
    std::vector<const geometry::SupportSurface*> found;
    std::vector<geometry::Polygon2d> polygons;
    for (const auto& s : cell.scene.support_surfaces) {
      if (std::abs(s.height - t.height) > 0.005 || iou({xy(s.polygon)}, truth_polygon) == 0) continue;
      found.push_back(&s);
      polygons.push_back(xy(s.polygon));
    }
    ASSERT_FALSE(found.empty()) << GetParam() << ": true surface " << t.id << " not found";
    const double v = iou(polygons, truth_polygon);
    double area = 0, height_error = 0, tilt = 0;
    std::string ids;
    for (const auto* s : found) {
      area += s->area_m2;
      height_error = std::max(height_error, std::abs(s->height - t.height));
      tilt = std::max(tilt, angleDeg(s->normal, t.normal));
      ids += (ids.empty() ? "" : "+") + s->id;
    }
    std::printf("[ %-10s ] %-10s -> %-24s height error %.1f mm, IoU %.4f, area %.4f vs %.4f m2, tilt %.2f deg\n",
                GetParam(), t.id.c_str(), ids.c_str(), height_error * 1000, v, area, t.area_m2, tilt);
    EXPECT_LT(height_error, 0.005) << t.id;
    EXPECT_GE(v, kMinIou) << t.id;
    // Placements trust the polygon: no corner of it may lie more than two of its 1 cm cells past
    // the true edge (where a thin wall stands on the edge, its foot may join the outline).
    for (const auto& polygon : polygons)
      for (const auto& corner : polygon) {
        if (!geometry::contains(truth_polygon, corner)) {
          EXPECT_LE(geometry::distanceToBoundary(truth_polygon, corner), 0.02)
              << t.id << ": a corner past the true edge";
        }
      }
  }
}

TEST_P(DefaultDataset, ObstaclePolyhedraHoldTheTrueSurfacesWithoutSwallowingSpace) {
  const Truth truth = truthOf(dir());
  const perception::Dataset d = perception::openDataset(dir());
  std::vector<perception::PointCloud> frames;
  for (std::size_t f = 0; f < d.frames.size(); ++f) frames.push_back(perception::readFrame(d, f));
  const perception::PerceivedCell cell = perceiveWithoutTheRobot(d);
  std::vector<ConvexSolid> built;
  std::vector<const geometry::Obstacle*> perceived;  // the convex ones, not the unknown space's cells
  for (const auto& o : cell.scene.obstacles) {
    if (o.kind == "unknown") continue;
    built.emplace_back(*o.mesh);
    perceived.push_back(&o);
  }
  std::vector<ConvexSolid> solids;
  for (const auto& s : truth.solids) solids.emplace_back(s.second);

  std::mt19937 rng(7);
  std::size_t all_points = 0, all_held = 0;
  for (std::size_t s = 0; s < truth.solids.size(); ++s) {
    const auto points = seen(d, frames, sampleSurface(truth.solids[s].second, 2e5, rng));  // about one every 2 mm
    if (points.size() < 20) continue;                                                      // hidden from every frame
    std::size_t held = 0;
    for (const auto& p : points)
      held += std::any_of(built.begin(), built.end(), [&](const ConvexSolid& b) { return b.depth(p) > -kTolerance; });
    const double share = static_cast<double>(held) / static_cast<double>(points.size());
    std::printf("[ %-10s ] %-24s %6zu seen surface points, %.2f%% held\n", GetParam(), truth.solids[s].first.c_str(),
                points.size(), 100 * share);
    EXPECT_GE(share, 0.99) << truth.solids[s].first;
    all_points += points.size();
    all_held += held;
  }
  const double overall = static_cast<double>(all_held) / static_cast<double>(all_points);
  std::printf("[ %-10s ] all true surfaces: %.2f%% of %zu seen points held\n", GetParam(), 100 * overall, all_points);
  EXPECT_GE(overall, 0.99);
  // Volume: sample each polyhedron; the share of it inside the truth (grown by the tolerance).
  for (std::size_t b = 0; b < built.size(); ++b) {
    std::uniform_real_distribution<double> u(0, 1);
    const Eigen::AlignedBox3d& box = built[b].box;
    std::size_t inside = 0, true_inside = 0;
    for (int k = 0; k < 20000; ++k) {
      const Eigen::Vector3d p = box.min() + box.sizes().cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
      if (built[b].depth(p) < 0) continue;
      ++inside;
      true_inside +=
          std::any_of(solids.begin(), solids.end(), [&](const ConvexSolid& t) { return t.depth(p) > -kTolerance; });
    }
    if (inside < 100) continue;  // thinner than the sampling resolves
    const double ratio = static_cast<double>(inside) / std::max<std::size_t>(true_inside, 1);
    if (ratio > 1.3)
      std::printf("[ %-10s ] %-24s volume %.2f times what it holds of the truth\n", GetParam(),
                  perceived[b]->id.c_str(), ratio);
    EXPECT_LE(ratio, 1.3) << perceived[b]->id << " (" << perceived[b]->kind << ")";
  }
}

// The unknown obstacle (issue 15) is where no view reached and not where one did: the midpoints
// of frame 0's rays to its readings in the workspace lie in no unknown cell; points 5 cm inside
// the table (under its top, which no ray passes) lie in one; and more views leave less unknown.
TEST_P(DefaultDataset, UnknownSpaceIsWhereNoViewReached) {
  perception::Dataset d = perception::openDataset(dir());
  perception::PerceptionOptions options;
  options.robot_filter.robot = hironx();
  const perception::PerceivedCell cell = perception::perceive(d, options);
  std::vector<Eigen::AlignedBox3d> cells;
  for (const auto& o : cell.scene.obstacles) {
    if (o.kind != "unknown") continue;
    for (const auto& piece : geometry::connectedPieces(*o.mesh)) {
      Eigen::AlignedBox3d box;
      for (const auto& v : piece.vertices) box.extend(v);
      cells.push_back(box);
    }
  }
  ASSERT_FALSE(cells.empty()) << "no unknown obstacle";
  const auto unknown = [&](const Eigen::Vector3d& p) {
    return std::any_of(cells.begin(), cells.end(), [&](const Eigen::AlignedBox3d& b) { return b.contains(p); });
  };
  perception::PointCloud frame = perception::readFrame(d, 0);
  const geometry::Pose T = *d.frames[0].camera_pose;
  const Eigen::Vector3d camera = T.translation();
  const Eigen::AlignedBox3d workspace(Eigen::Vector3d(-0.6, -1.2, -0.6), Eigen::Vector3d(1.5, 1.2, 1.0));
  std::size_t rays = 0, through_unknown = 0;
  for (std::size_t i = 0; i < frame.size(); i += 53) {
    if (!frame.points[i].allFinite()) continue;
    const Eigen::Vector3d p = T * frame.points[i].cast<double>();
    if (!workspace.contains(p)) continue;
    ++rays;
    through_unknown += unknown(camera + 0.5 * (p - camera));
  }
  const geometry::SupportSurface& table = cell.scene.surface("table");
  std::size_t inside = 0, inside_unknown = 0;
  Eigen::AlignedBox3d box;
  for (const auto& v : table.polygon) box.extend(v);
  for (double x = box.min().x(); x < box.max().x(); x += 0.03)
    for (double y = box.min().y(); y < box.max().y(); y += 0.03) {
      const Eigen::Vector3d p(x, y, table.height - 0.05);
      if (!table.covers(p)) continue;
      ++inside;
      inside_unknown += unknown(p);
    }
  d.frames.resize(1);
  const perception::PerceivedCell one = perception::perceive(d, options);
  std::printf(
      "[ %-10s ] unknown obstacle: %zu cells; %zu of %zu ray midpoints in it, %zu of %zu points inside the table; "
      "unknown voxels: %zu with 1 frame, %zu with %zu\n",
      GetParam(), cells.size(), through_unknown, rays, inside_unknown, inside, one.stats.occupancy.unknown,
      cell.stats.occupancy.unknown, cell.stats.frames);
  EXPECT_GT(rays, 1000u);
  EXPECT_LE(static_cast<double>(through_unknown), 0.005 * static_cast<double>(rays))
      << "unknown space where a view reached";
  EXPECT_GE(static_cast<double>(inside_unknown), 0.99 * static_cast<double>(inside))
      << "the table's inside not unknown";
  EXPECT_GT(one.stats.occupancy.unknown, cell.stats.occupancy.unknown) << "more views must leave less unknown";
}

INSTANTIATE_TEST_SUITE_P(Recordings, DefaultDataset, ::testing::Values("paper_cell", "tray_cell"));

}  // namespace
}  // namespace cellplan::test
