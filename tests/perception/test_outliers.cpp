// Perception's statistical outlier removal (voxel-neighbour search) against PCL's (k-d tree) on
// real Kinect frames and a frame of the default recording, voxel-filtered as perceive() does.
#include <gtest/gtest.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdio>
#include <unordered_set>

#include "perception/cloud_ops.h"
#include "perception/dataset.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
using namespace cellplan;

constexpr float kVoxel = 0.005f;  // perceive()'s fusion grid

// The indices PCL's StatisticalOutlierRemoval keeps (k = 12, 2 deviations: perceive()'s).
std::unordered_set<std::size_t> keptByPcl(const perception::PointCloud& cloud) {
  auto pcl_cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : cloud.points) pcl_cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> filter;
  filter.setInputCloud(pcl_cloud);
  filter.setMeanK(12);
  filter.setStddevMulThresh(2.0);
  pcl::Indices kept;
  filter.filter(kept);
  return {kept.begin(), kept.end()};
}

void expectKeepsWhatPclKeeps(const perception::PointCloud& frame, const std::string& name) {
  const perception::PointCloud fused = perception::voxelFilter({&frame}, kVoxel);
  const auto pcl_kept = keptByPcl(fused);
  // Points are matched by position: removeOutliers keeps the cloud's order.
  perception::PointCloud indexed = fused;
  indexed.labels.resize(fused.size());
  for (std::size_t i = 0; i < fused.size(); ++i) indexed.labels[i] = static_cast<std::uint32_t>(i);
  const perception::PointCloud ours = perception::removeOutliers(indexed, kVoxel);
  std::unordered_set<std::size_t> our_kept(ours.labels.begin(), ours.labels.end());
  std::size_t disagree = 0;
  for (std::size_t i = 0; i < fused.size(); ++i) disagree += our_kept.count(i) != pcl_kept.count(i);
  const double share = static_cast<double>(disagree) / static_cast<double>(fused.size());
  std::printf("[ %s ] %zu points: PCL removes %zu, ours %zu, decisions differ on %zu (%.2f %%)\n", name.c_str(),
              fused.size(), fused.size() - pcl_kept.size(), fused.size() - our_kept.size(), disagree, 100.0 * share);
  // Both remove what lies above the same statistic's threshold; the neighbours beyond two voxels
  // are only bounded, so decisions may differ near the threshold (0.07-0.96 % of the points on
  // these frames), never on many points.
  EXPECT_LT(share, 0.02) << name;
  EXPECT_GT(fused.size() - our_kept.size(), 0u) << name << ": a real frame has outliers";
}

TEST(OutlierRemoval, KeepsWhatPclKeepsOnRealFrames) {
  const fs::path dir = test::sharedDir() / "data/kinect/mosd-learn";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is absent: the real frames are in ../shared";
  for (const char* name : {"learn0", "learn10", "learn21", "learn33", "learn40"}) {
    const perception::Dataset d = perception::openDataset(dir / (std::string(name) + ".pcd"));
    expectKeepsWhatPclKeeps(perception::readFrame(d, 0), name);
  }
}

TEST(OutlierRemoval, KeepsWhatPclKeepsOnTheDefaultRecording) {
  const perception::Dataset d = perception::openDataset(cellplan::test::datasetsDir() / "recordings/paper_cell");
  perception::PointCloud frame = perception::readFrame(d, 0);
  perception::transformCloud(frame, *d.frames[0].camera_pose);
  expectKeepsWhatPclKeeps(frame, "paper_cell frame 0");
}

}  // namespace
