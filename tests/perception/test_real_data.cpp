// Perception on real recordings (mOSD tabletop frames, ../shared): the table and the box tops.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>

#include "geometry/errors.h"
#include "perception/model_registration.h"
#include "perception/perceive.h"
#include "perception_test_support.h"
#include "test_support.h"

namespace cellplan::test {
namespace {

namespace fs = std::filesystem;
using perception::PointCloud;

const char* kFrames[] = {"learn0",  "learn5",  "learn10", "learn17", "learn21",
                         "learn25", "learn30", "learn33", "learn40"};

fs::path mosd(const std::string& name) { return sharedDir() / "data/kinect/mosd-learn" / (name + ".pcd"); }

struct Labelled {
  std::map<std::uint32_t, std::vector<Eigen::Vector3d>> by_label;  // valid points by their mOSD label
  std::vector<Eigen::Vector3d> table;                              // labels 1-9
};

// The labels straight from the file (through the reader, which keeps them point for point).
Labelled labelled(const fs::path& file) {
  const perception::Dataset d = perception::openDataset(file);
  const PointCloud cloud = perception::readFrame(d, 0);
  Labelled out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite() || cloud.labels[i] == 0) continue;
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    out.by_label[cloud.labels[i]].push_back(p);
    if (cloud.labels[i] >= 1 && cloud.labels[i] <= 9) out.table.push_back(p);
  }
  return out;
}

class MosdFrame : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    if (!fs::exists(mosd(GetParam())))
      GTEST_SKIP() << mosd(GetParam()) << " absent: the shared real data is not on this machine";
  }
};

// The support surfaces in the plane of the labelled table: the table, cut in pieces where a hole
// no view saw lies inside it.
std::vector<const geometry::SupportSurface*> tableSurfaces(const geometry::Scene& scene, const Plane& table) {
  std::vector<const geometry::SupportSurface*> out;
  for (const auto& s : scene.support_surfaces)
    if (angleDeg(s.normal, table.normal) < 3.0 && std::abs(s.normal.dot(table.centroid) + s.offset) < 0.01)
      out.push_back(&s);
  return out;
}

// Whether some point lies within `radius` of p (all in one 2-D frame), by a grid of buckets.
class NearTest {
 public:
  NearTest(const std::vector<Eigen::Vector2d>& points, double radius) : radius_(radius) {
    for (const auto& p : points) buckets_[key(p)].push_back(p);
  }
  bool near(const Eigen::Vector2d& p) const {
    const auto [cx, cy] = key(p);
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy) {
        const auto it = buckets_.find({cx + dx, cy + dy});
        if (it == buckets_.end()) continue;
        for (const auto& q : it->second)
          if ((q - p).norm() <= radius_) return true;
      }
    return false;
  }

 private:
  std::pair<long, long> key(const Eigen::Vector2d& p) const {
    return {std::lround(std::floor(p.x() / radius_)), std::lround(std::floor(p.y() / radius_))};
  }
  double radius_;
  std::map<std::pair<long, long>, std::vector<Eigen::Vector2d>> buckets_;
};

// The table claims only observed support (issue 15): it covers the labelled table points, lies
// near what was observed (seen from above: a footprint under a box top is near the top's points,
// a shadow behind it is near nothing), and its area is the labelled table's plus the footprints
// of the labelled objects standing on it.
TEST_P(MosdFrame, TableClaimsTheObservedTableAndNoShadows) {
  const Labelled truth = labelled(mosd(GetParam()));
  ASSERT_GT(truth.table.size(), 1000u);
  const perception::PerceivedCell cell = perception::perceive(perception::openDataset(mosd(GetParam())));
  // The camera is at the origin, above the table: the true plane's normal points towards it.
  const Plane fit = leastSquaresPlane(truth.table, -truth.table.front());
  const std::vector<const geometry::SupportSurface*> table = tableSurfaces(cell.scene, fit);
  ASSERT_FALSE(table.empty()) << "no support surface in the labelled table's plane";
  const geometry::SupportSurface& frame = *table.front();  // one 2-D frame for all of them
  double angle = 0;
  for (const auto* s : table) angle = std::max(angle, angleDeg(s->normal, fit.normal));
  const double offset_error = std::abs(frame.normal.dot(fit.centroid) + frame.offset);

  std::vector<geometry::Polygon2d> polygons;
  double claimed = 0;
  for (const auto* s : table) {
    polygons.push_back(onSurface(frame, s->polygon));
    claimed += s->area_m2;
  }
  const auto onTable = [&](const Eigen::Vector2d& p) {
    return std::any_of(polygons.begin(), polygons.end(), [&](const auto& poly) { return geometry::contains(poly, p); });
  };
  std::size_t inside = 0;
  const std::vector<Eigen::Vector2d> table_points = onSurface(frame, truth.table);
  for (const auto& p : table_points) inside += onTable(p);
  const double inside_fraction = static_cast<double>(inside) / static_cast<double>(table_points.size());

  // The claimed area on a 5 mm grid: the share of it more than 3 cm from every observed point.
  std::vector<Eigen::Vector3d> observed, standing = truth.table;
  for (const auto& [label, points] : truth.by_label) {
    observed.insert(observed.end(), points.begin(), points.end());
    if (label < 20) continue;
    double lowest = 1e9;
    for (const auto& p : points) lowest = std::min(lowest, fit.normal.dot(p - fit.centroid));
    if (lowest <= 0.03) standing.insert(standing.end(), points.begin(), points.end());  // stands on the table
  }
  const NearTest near(onSurface(frame, observed), 0.03);
  std::size_t samples = 0, unobserved = 0;
  const double step = 0.005;
  for (const auto& poly : polygons) {
    Eigen::AlignedBox2d box;
    for (const auto& p : poly) box.extend(p);
    for (double x = box.min().x() + step / 2; x < box.max().x(); x += step)
      for (double y = box.min().y() + step / 2; y < box.max().y(); y += step) {
        if (!geometry::contains(poly, {x, y})) continue;
        ++samples;
        unobserved += !near.near({x, y});
      }
  }
  const double unobserved_share = samples ? static_cast<double>(unobserved) / static_cast<double>(samples) : 0.0;
  const double truth_area = coveredArea(onSurface(frame, standing), 0.01);
  const double area_ratio = claimed / truth_area;
  std::printf(
      "[ %-7s ] table: %zu surface(s), angle %.2f deg, offset %.1f mm, %.1f%% of %zu labelled points inside, "
      "%.1f%% of the claimed area over 3 cm from an observed point, area %.3f m2 vs %.3f m2 table + footprints "
      "(ratio %.3f)\n",
      GetParam(), table.size(), angle, offset_error * 1000, 100 * inside_fraction, truth.table.size(),
      100 * unobserved_share, claimed, truth_area, area_ratio);
  EXPECT_LT(angle, 2.0);
  EXPECT_LT(offset_error, 0.01);
  EXPECT_GE(inside_fraction, 0.90);
  EXPECT_LE(unobserved_share, 0.10);
  EXPECT_GE(area_ratio, 0.85);
  EXPECT_LE(area_ratio, 1.3);
}

// A box top is what lies within 1 cm of an object's highest points: where that patch is level
// (within 10 degrees of the table's normal) and covers 5 x 5 cm, a support surface must be there.
TEST_P(MosdFrame, BoxTopsOfFiveCentimetresAreSupportSurfaces) {
  const Labelled truth = labelled(mosd(GetParam()));
  const perception::PerceivedCell cell = perception::perceive(perception::openDataset(mosd(GetParam())));
  const Plane table = leastSquaresPlane(truth.table, -truth.table.front());
  int expected = 0, found = 0;
  for (const auto& [label, points] : truth.by_label) {
    if (label < 20) continue;
    double top = -1e9;
    for (const auto& p : points) top = std::max(top, table.normal.dot(p - table.centroid));
    std::vector<Eigen::Vector3d> patch;
    for (const auto& p : points)
      if (table.normal.dot(p - table.centroid) > top - 0.01) patch.push_back(p);
    if (patch.size() < 50) continue;
    const Plane fit = leastSquaresPlane(patch, table.normal);
    if (angleDeg(fit.normal, table.normal) > 10.0) continue;
    geometry::SupportSurface level;  // the patch in the table's frame, to measure its area
    level.normal = table.normal;
    level.offset = table.offset();
    // The area the patch's points cover on a 5 mm grid: unlike a hull, a few stray mislabelled
    // points do not inflate it, and at mOSD's ranges (0.7-1.2 m) a pixel is under 2.5 mm.
    // A 5 x 5 cm top covers up to 5.5 x 5.5 cm of 5 mm cells (half a cell of slack at each edge).
    const double covered = coveredArea(onSurface(level, patch), 0.005);
    if (covered < 0.055 * 0.055) continue;
    ++expected;
    const double height = table.normal.dot(fit.centroid - table.centroid);
    const geometry::SupportSurface* match = nullptr;
    std::size_t best = 0;
    for (const auto& s : cell.scene.support_surfaces) {
      if (std::abs(s.normal.dot(fit.centroid) + s.offset) > 0.01) continue;
      std::size_t inside = 0;
      const auto poly = s.polygon2d();
      for (const auto& p : onSurface(s, patch)) inside += geometry::contains(poly, p);
      if (inside > best) best = inside, match = &s;
    }
    const double share = static_cast<double>(best) / static_cast<double>(patch.size());
    std::printf(
        "[ %-7s ] object %u: level top %.0f cm2 at %.0f mm above the table -> %s (%.0f%% of its points inside)\n",
        GetParam(), label, covered * 1e4, height * 1000, match ? match->id.c_str() : "NOT FOUND", 100 * share);
    if (match && share >= 0.5) ++found;
  }
  EXPECT_EQ(found, expected) << "level box tops of at least 5 x 5 cm not found as support surfaces";
}

// A perceived object's mesh in the scene's frame as half-spaces, grown by `margin`.
struct Hull {
  std::vector<Eigen::Vector4d> planes;
  bool contains(const Eigen::Vector3d& p) const {
    return std::all_of(planes.begin(), planes.end(),
                       [&](const Eigen::Vector4d& h) { return h.head<3>().dot(p) + h.w() <= 0; });
  }
};
Hull hullOf(const geometry::PerceivedObject& o, double margin) {
  Hull h;
  for (const Eigen::Vector3i& t : o.mesh->triangles) {
    const Eigen::Vector3d a = o.pose * o.mesh->vertices[t[0]], b = o.pose * o.mesh->vertices[t[1]],
                          c = o.pose * o.mesh->vertices[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-12) continue;
    h.planes.emplace_back(n.x() / n.norm(), n.y() / n.norm(), n.z() / n.norm(), -n.normalized().dot(a) - margin);
  }
  return h;
}

// The objects perceived cover the labelled ones: each labelled object (mOSD labels 20-29 the
// first, 30-39 the second, ...) has most of its points (over half) inside one candidate's mesh
// (grown by 1 cm: the fusion voxel and the sensor's noise); and no candidate claims the table: each
// holds under 5 % of the table's points, and most of the labelled points inside it are an
// object's (the table's there are those its foot stands among).
TEST_P(MosdFrame, ObjectCandidatesCoverTheLabelledObjectsAndNoneClaimsTheTable) {
  const Labelled truth = labelled(mosd(GetParam()));
  const perception::PerceivedCell cell = perception::perceive(perception::openDataset(mosd(GetParam())));
  const std::vector<geometry::PerceivedObject>& objects = cell.scene.objects;
  ASSERT_FALSE(objects.empty());
  std::vector<Hull> hulls, exact;
  for (const auto& o : objects) hulls.push_back(hullOf(o, 0.01)), exact.push_back(hullOf(o, 0.0));
  std::map<std::uint32_t, std::vector<Eigen::Vector3d>> by_object;
  for (const auto& [label, points] : truth.by_label)
    if (label >= 20) by_object[label / 10].insert(by_object[label / 10].end(), points.begin(), points.end());
  ASSERT_FALSE(by_object.empty());
  for (const auto& [object, points] : by_object) {
    double best = 0;
    std::size_t best_k = 0;
    for (std::size_t k = 0; k < hulls.size(); ++k) {
      const auto inside =
          std::count_if(points.begin(), points.end(), [&](const auto& p) { return hulls[k].contains(p); });
      const double share = static_cast<double>(inside) / static_cast<double>(points.size());
      if (share > best) best = share, best_k = k;
    }
    std::printf("%s: labelled object %u (%zu points): %.0f %% inside %s\n", GetParam(), object, points.size(),
                100 * best, objects[best_k].id.c_str());
    EXPECT_GT(best, 0.5) << "labelled object " << object << " is not mostly inside one candidate";
  }
  for (std::size_t k = 0; k < exact.size(); ++k) {
    std::size_t table = 0, all = 0;
    for (const auto& p : truth.table) table += exact[k].contains(p);
    for (const auto& [label, points] : truth.by_label)
      for (const auto& p : points) all += exact[k].contains(p);
    const double share = all ? static_cast<double>(table) / static_cast<double>(all) : 0.0;
    const double of_table = static_cast<double>(table) / static_cast<double>(truth.table.size());
    std::printf("%s: %s holds %zu labelled points, %.1f %% of them the table's (%.2f %% of the table)\n", GetParam(),
                objects[k].id.c_str(), all, 100 * share, 100 * of_table);
    EXPECT_LT(share, 0.5) << objects[k].id << " is more table than object";
    EXPECT_LT(of_table, 0.05) << objects[k].id << " claims the table";
    EXPECT_NE(objects[k].support, "") << objects[k].id;
  }
}

INSTANTIATE_TEST_SUITE_P(Mosd, MosdFrame, ::testing::ValuesIn(kFrames));

// A labelled object's own measure, from its labelled points and the table's, independent of the
// segmentation: its footprint's smallest rectangle on the table's plane (the camera sees its top
// and front, so the footprint is whole though the back is not), and its height over the plane.
struct Measured {
  double length = 0, width = 0, height = 0;
};
Measured measure(const std::vector<Eigen::Vector3d>& points, const Plane& table) {
  const Eigen::Vector3d n = table.normal;
  const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
  std::vector<Eigen::Vector2d> footprint;
  Measured m;
  for (const auto& p : points) {
    footprint.emplace_back(a.dot(p), b.dot(p));
    m.height = std::max(m.height, n.dot(p - table.centroid));
  }
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 180; ++k) {  // every degree: the rectangle's heading
    const double t = k * M_PI / 180;
    const Eigen::Vector2d u(std::cos(t), std::sin(t)), v(-u.y(), u.x());
    Eigen::AlignedBox2d box;
    for (const auto& q : footprint) box.extend(Eigen::Vector2d(u.dot(q), v.dot(q)));
    if (box.volume() < best) best = box.volume(), m.length = box.sizes().maxCoeff(), m.width = box.sizes().minCoeff();
  }
  return m;
}

// The perceived object holding most of a labelled object's points.
const geometry::PerceivedObject* holding(const std::vector<geometry::PerceivedObject>& objects,
                                         const std::vector<Eigen::Vector3d>& points) {
  const geometry::PerceivedObject* best = nullptr;
  long most = 0;
  for (const auto& o : objects) {
    const Hull h = hullOf(o, 0.01);
    const long in = std::count_if(points.begin(), points.end(), [&](const auto& p) { return h.contains(p); });
    if (in > most) most = in, best = &o;
  }
  return best;
}

// A known model registered to its perceived object (perception/model_registration.h): a box and a
// cylinder of the labelled objects' own measure fit within the stated limits (6 mm RMS, 70 %
// within 1 cm); the same models half as large again are refused, with the numbers.
class Registration : public ::testing::TestWithParam<std::tuple<const char*, std::uint32_t, bool>> {};

TEST_P(Registration, AModelOfTheObjectsMeasureFitsAndALargerOneIsRefused) {
  const auto [frame, label, cylinder] = GetParam();
  if (!fs::exists(mosd(frame))) GTEST_SKIP() << mosd(frame) << " absent: the shared real data is not on this machine";
  const Labelled truth = labelled(mosd(frame));
  std::vector<Eigen::Vector3d> points;
  for (const auto& [l, p] : truth.by_label)
    if (l / 10 == label) points.insert(points.end(), p.begin(), p.end());
  ASSERT_FALSE(points.empty());
  const Plane table = leastSquaresPlane(truth.table, -truth.table.front());
  const Measured m = measure(points, table);
  const perception::PerceivedCell cell = perception::perceive(perception::openDataset(mosd(frame)));
  const geometry::PerceivedObject* object = holding(cell.scene.objects, points);
  ASSERT_NE(object, nullptr);
  for (const double scale : {1.0, 1.5}) {
    geometry::TriangleMesh model =
        cylinder ? geometry::triangulated(geometry::Cylinder{0.5 * m.length * scale, m.height * scale}, 48)
                 : geometry::triangulated(geometry::Box{Eigen::Vector3d(m.length, m.width, m.height) * scale});
    const perception::ModelFit fit = perception::registerModel(model, cell.cloud, *object, cell.occupancy.get());
    std::printf("%s object %u (%s %.3f x %.3f x %.3f m, x%.1f) on %s: %s\n", frame, label,
                cylinder ? "cylinder" : "box", m.length, m.width, m.height, scale, object->id.c_str(), fit.why.c_str());
    if (scale == 1.0) {
      EXPECT_TRUE(fit.accepted) << fit.why;
      EXPECT_LE(fit.rms, 0.006);
    } else {
      EXPECT_FALSE(fit.accepted) << fit.why;
      EXPECT_NE(fit.why.find("a poor fit"), std::string::npos) << fit.why;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Mosd, Registration,
                         ::testing::Values(std::tuple{"learn0", 3u, false}, std::tuple{"learn5", 2u, false},
                                           std::tuple{"learn30", 2u, true}));

// A folder of unposed frames is fused as one view: two different real scenes are refused, naming
// the frame and why; the same frame twice is one scene.
TEST(UnposedFrames, OfDifferentScenesAreRefusedAsOneRecording) {
  if (!fs::exists(mosd("learn0")) || !fs::exists(mosd("learn5")))
    GTEST_SKIP() << "the shared real data is not on this machine";
  const fs::path dir = fs::temp_directory_path() / ("cellplan_unposed_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "two"), fs::create_directories(dir / "same");
  fs::create_symlink(fs::absolute(mosd("learn0")), dir / "two/0.pcd");
  fs::create_symlink(fs::absolute(mosd("learn5")), dir / "two/1.pcd");
  fs::create_symlink(fs::absolute(mosd("learn0")), dir / "same/0.pcd");
  fs::create_symlink(fs::absolute(mosd("learn0")), dir / "same/1.pcd");
  try {
    perception::perceive(perception::openDataset(dir / "two"));
    ADD_FAILURE() << "two scenes fused";
  } catch (const geometry::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1.pcd is not a view of the scene of 0.pcd"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(perception::perceive(perception::openDataset(dir / "same")).scene.support_surfaces.empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cellplan::test
