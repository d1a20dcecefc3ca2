// The occupancy map on frames whose answer is known by construction: a camera facing a wall.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <filesystem>
#include <limits>

#include "perception/occupancy.h"

namespace {

using cellplan::perception::OccupancyCounts;
using cellplan::perception::OccupancyMap;
using cellplan::perception::PointCloud;
using cellplan::perception::Space;
using cellplan::perception::UnknownSpace;

const Eigen::AlignedBox3d kRegion(Eigen::Vector3d(-0.1, -0.3, -0.3), Eigen::Vector3d(1.3, 0.3, 0.3));

// Readings on the plane x = `x` over |y|, |z| <= half, every 5 mm, seen from the origin.
PointCloud wall(double x, double half) {
  PointCloud c;
  for (double y = -half; y <= half + 1e-9; y += 0.005)
    for (double z = -half; z <= half + 1e-9; z += 0.005) c.points.emplace_back(x, y, z);
  c.width = static_cast<int>(c.points.size());
  return c;
}

// The map after one view from the origin of a wall 0.4 m a side at x = 1.01.
OccupancyMap facingTheWall() {
  OccupancyMap map(kRegion, 0.02);
  const PointCloud w = wall(1.01, 0.2);
  map.insertFrame(w, w, Eigen::Vector3d::Zero());
  return map;
}

TEST(OccupancyMap, FreeBeforeTheWallOccupiedAtItUnknownBehindAndBeside) {
  const OccupancyMap map = facingTheWall();
  EXPECT_EQ(map.at({0.5, 0.0, 0.0}), Space::Free);
  EXPECT_EQ(map.at({0.9, 0.15, -0.15}), Space::Free);
  EXPECT_EQ(map.at({1.01, 0.0, 0.0}), Space::Occupied);
  EXPECT_EQ(map.at({1.01, 0.19, 0.19}), Space::Occupied);
  EXPECT_EQ(map.at({1.2, 0.0, 0.0}), Space::Unknown);   // behind it: in its shadow
  EXPECT_EQ(map.at({0.5, 0.28, 0.0}), Space::Unknown);  // beside every ray
  EXPECT_EQ(map.at({2.0, 0.0, 0.0}), Space::Unknown);   // outside the region
  const auto counts = map.count(kRegion);
  EXPECT_GT(counts.free, 1000u);
  // The wall, 0.4 m a side, crosses 21 or 22 voxels a side of 2 cm (its edges need not meet the
  // voxels' faces), in one layer.
  EXPECT_GE(counts.occupied, 21u * 21u);
  EXPECT_LE(counts.occupied, 22u * 22u);
}

TEST(OccupancyMap, AReadingNotOccupyingFreesUpToItAndNoMore) {
  // The robot's own links: seen, so the space up to them is free, but not the cell's obstacle.
  OccupancyMap map(kRegion, 0.02);
  map.insertFrame(wall(1.01, 0.2), PointCloud{}, Eigen::Vector3d::Zero());
  EXPECT_EQ(map.at({0.5, 0.0, 0.0}), Space::Free);
  EXPECT_EQ(map.at({1.01, 0.0, 0.0}), Space::Unknown);
  EXPECT_EQ(map.count(kRegion).occupied, 0u);
}

TEST(OccupancyMap, MissingReadingsFreeNothing) {
  OccupancyMap map(kRegion, 0.02);
  PointCloud none;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  none.points.assign(1000, Eigen::Vector3f(nan, nan, nan));
  map.insertFrame(none, none, Eigen::Vector3d::Zero());
  const auto counts = map.count(kRegion);
  EXPECT_EQ(counts.free + counts.occupied, 0u);
}

TEST(OccupancyMap, AReadingBeyondTheRegionFreesTheWholeCrossing) {
  OccupancyMap map(kRegion, 0.02);
  map.insertFrame(wall(3.0, 0.5), PointCloud{}, Eigen::Vector3d::Zero());
  EXPECT_EQ(map.at({1.25, 0.0, 0.0}), Space::Free);
  EXPECT_EQ(map.at({0.6, 0.05, 0.05}), Space::Free);
}

TEST(OccupancyMap, LaterViewsThatSeeThroughAVoxelFreeIt) {
  // Seen occupied once, then seen through three times: OctoMap's log-odds say free (0.85 - 3 x 0.41 < 0).
  OccupancyMap map(kRegion, 0.02);
  const PointCloud near = wall(0.61, 0.1);
  map.insertFrame(near, near, Eigen::Vector3d::Zero());
  ASSERT_EQ(map.at({0.61, 0.0, 0.0}), Space::Occupied);
  const PointCloud far = wall(1.01, 0.2);
  for (int i = 0; i < 3; ++i) map.insertFrame(far, far, Eigen::Vector3d::Zero());
  EXPECT_EQ(map.at({0.61, 0.0, 0.0}), Space::Free);
  EXPECT_EQ(map.at({1.01, 0.0, 0.0}), Space::Occupied);
}

TEST(OccupancyMap, UnknownBoxesCoverExactlyTheUnknownVoxels) {
  const OccupancyMap map = facingTheWall();
  const UnknownSpace space = map.unknownSpace(kRegion);
  const auto& boxes = space.boxes;
  // Its counts are count()'s.
  const OccupancyCounts counts = map.count(kRegion);
  EXPECT_EQ(space.counts.free, counts.free);
  EXPECT_EQ(space.counts.occupied, counts.occupied);
  EXPECT_EQ(space.counts.unknown, counts.unknown);
  EXPECT_GT(counts.free, 0u);
  EXPECT_GT(counts.occupied, 0u);
  double volume = 0;
  for (const auto& b : boxes) volume += b.volume();
  EXPECT_NEAR(volume / std::pow(0.02, 3), static_cast<double>(map.count(kRegion).unknown), 0.5);
  // And a voxel inside a box is unknown.
  for (const auto& b : boxes) EXPECT_EQ(map.at(b.center()), Space::Unknown);
}

TEST(OccupancyMap, WrittenAsAnOctoMapTheVoxelsKeepTheirState) {
  const OccupancyMap map = facingTheWall();
  const auto file = std::filesystem::temp_directory_path() / "cellplan_test_occupancy.bt";
  map.writeOcTree(file);
  octomap::OcTree tree(file.string());
  std::filesystem::remove(file);
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.02);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(1.01, 0, 0), Eigen::Vector3d(1.2, 0, 0),
                                   Eigen::Vector3d(0.9, 0.15, -0.15)}) {
    const octomap::OcTreeNode* node = tree.search(p.x(), p.y(), p.z());
    const Space s = !node ? Space::Unknown : tree.isNodeOccupied(node) ? Space::Occupied : Space::Free;
    EXPECT_EQ(s, map.at(p)) << p.transpose();
  }
}

}  // namespace
