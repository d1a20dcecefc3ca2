// Perception's Euclidean clustering (grid rows and union-find) against PCL's
// EuclideanClusterExtraction (k-d tree) on real Kinect frames and a frame of the default
// recording, voxel-filtered as perceive() does, at the tolerances the obstacle stage uses.
#include <gtest/gtest.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <cstdio>
#include <set>

#include "perception/cloud_ops.h"
#include "perception/dataset.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
using namespace cellplan;
using Clusters = std::vector<std::vector<std::size_t>>;

constexpr float kVoxel = 0.005f;  // perceive()'s fusion grid

// PCL's clusters of cloud.points[index[k]], as cloud indices.
Clusters pclClusters(const perception::PointCloud& cloud, const std::vector<std::size_t>& index, double tolerance,
                     int min_points) {
  auto pcl_cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const std::size_t i : index) {
    const Eigen::Vector3f& p = cloud.points[i];
    pcl_cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(pcl_cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance);
  ec.setMinClusterSize(min_points);
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(pcl_cloud);
  std::vector<pcl::PointIndices> found;
  ec.extract(found);
  Clusters clusters;
  for (const pcl::PointIndices& c : found) {
    clusters.emplace_back();
    for (const int k : c.indices) clusters.back().push_back(index[static_cast<std::size_t>(k)]);
  }
  return clusters;
}

void expectSameClustersAsPcl(const perception::PointCloud& frame, const std::string& name) {
  const perception::PointCloud fused = perception::voxelFilter({&frame}, kVoxel);
  // Every other point, in a shuffled order: the obstacle stage clusters subsets in no set order.
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < fused.size(); i += 2) index.push_back((i * 7919) % fused.size());
  for (const double tolerance : {0.02, 0.01, 0.005}) {
    const Clusters ours = perception::euclideanClusters(fused, index, tolerance, 20);
    const Clusters theirs = pclClusters(fused, index, tolerance, 20);
    std::printf("[ %s ] %zu points, tolerance %.3f: %zu clusters (PCL %zu), largest %zu\n", name.c_str(), index.size(),
                tolerance, ours.size(), theirs.size(), ours.empty() ? 0 : ours.front().size());
    ASSERT_FALSE(ours.empty()) << name;
    // The same clusters, each listing its points in the same order (a convex hull's mesh depends
    // on it); sizes in the same descending order (PCL leaves the order of equal sizes open).
    EXPECT_EQ(std::set<std::vector<std::size_t>>(ours.begin(), ours.end()),
              std::set<std::vector<std::size_t>>(theirs.begin(), theirs.end()))
        << name << " at " << tolerance;
    ASSERT_EQ(ours.size(), theirs.size());
    for (std::size_t c = 0; c < ours.size(); ++c) EXPECT_EQ(ours[c].size(), theirs[c].size()) << name << " " << c;
  }
}

TEST(EuclideanClusters, SameAsPclOnRealFrames) {
  const fs::path dir = test::sharedDir() / "data/kinect/mosd-learn";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is absent: the real frames are in ../shared";
  for (const char* name : {"learn0", "learn17", "learn33"}) {
    const perception::Dataset d = perception::openDataset(dir / (std::string(name) + ".pcd"));
    expectSameClustersAsPcl(perception::readFrame(d, 0), name);
  }
}

TEST(EuclideanClusters, SameAsPclOnTheDefaultRecording) {
  const perception::Dataset d = perception::openDataset(test::datasetsDir() / "recordings/paper_cell");
  perception::PointCloud frame = perception::readFrame(d, 0);
  perception::transformCloud(frame, *d.frames[0].camera_pose);
  expectSameClustersAsPcl(frame, "paper_cell frame 0");
}

TEST(EuclideanClusters, TooFewPointsOrNoneGiveNoCluster) {
  perception::PointCloud cloud;
  for (int i = 0; i < 10; ++i) cloud.points.emplace_back(0.001f * i, 0.0f, 0.0f);
  cloud.width = 10;
  std::vector<std::size_t> all(10);
  std::iota(all.begin(), all.end(), 0);
  EXPECT_TRUE(perception::euclideanClusters(cloud, {}, 0.02, 1).empty());
  EXPECT_TRUE(perception::euclideanClusters(cloud, all, 0.02, 11).empty());
  const Clusters one = perception::euclideanClusters(cloud, all, 0.02, 10);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one.front(), all);
  // Two chains 5 cm apart are two clusters; at a tolerance of 10 cm, one.
  for (int i = 0; i < 10; ++i) cloud.points.emplace_back(0.06f + 0.001f * i, 0.0f, 0.0f);
  cloud.width = 20;
  all.resize(20);
  std::iota(all.begin(), all.end(), 0);
  EXPECT_EQ(perception::euclideanClusters(cloud, all, 0.02, 5).size(), 2u);
  EXPECT_EQ(perception::euclideanClusters(cloud, all, 0.1, 5).size(), 1u);
}

// Points kilometres apart span more voxels than the radix sort's keys hold: sorted the other way,
// the same clusters.
TEST(EuclideanClusters, PointsKilometresApartAreClusteredToo) {
  perception::PointCloud cloud;
  for (const float far : {0.0f, 3000.0f})
    for (int i = 0; i < 30; ++i) cloud.points.emplace_back(far + 0.001f * i, -far, far);
  cloud.width = static_cast<int>(cloud.points.size());
  std::vector<std::size_t> all(cloud.points.size());
  std::iota(all.begin(), all.end(), 0);
  const Clusters two = perception::euclideanClusters(cloud, all, 0.005, 10);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0], std::vector<std::size_t>(all.begin(), all.begin() + 30));
  EXPECT_EQ(two[1], std::vector<std::size_t>(all.begin() + 30, all.end()));
}

}  // namespace
