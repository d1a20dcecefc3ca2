// Speed and accuracy of perception (issue 3 targets: one 640x480 frame to support surfaces in a
// median under 20 ms; the whole default dataset to scene.json under 2 s; issue 15: one frame's
// whole work, occupancy, surfaces and obstacles, in a median under 60 ms, and the support-surface
// stage within 1.5 times PCL's voxel grid + RANSAC dominant plane on the same frame, the ratio
// printed), and, side by side in the same run, a plain PCL SACSegmentation RANSAC plane on the
// same real frames with both accuracies against the least-squares plane of the mOSD points
// labelled table. Run with scripts/bench.sh (one core).

#include <benchmark/benchmark.h>
#include <malloc.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <filesystem>
#include <map>

#include "geometry/robot_loader.h"
#include "perception/cloud_ops.h"
#include "perception/perceive.h"
#include "test_paths.h"

namespace {

using namespace cellplan;
namespace fs = std::filesystem;

const fs::path kDatasets = test::datasetsDir();
const fs::path kShared = test::sharedDir();
const char* kMosd[] = {"learn0", "learn10", "learn21", "learn33", "learn40"};

// One frame of the default recording, read once; what is timed starts from the depth in memory.
struct DefaultFrame {
  perception::Dataset dataset = perception::openDataset(kDatasets / "recordings/paper_cell");
  perception::PointCloud cloud = perception::readFrame(dataset, 0);
};
const DefaultFrame& defaultFrame() {
  static const DefaultFrame frame;
  return frame;
}

void BM_FrameToSupportSurfaces(benchmark::State& state) {
  const DefaultFrame& f = defaultFrame();
  std::size_t surfaces = 0;
  for (auto _ : state) {
    perception::PointCloud cloud = perception::subsampleOrganised(f.cloud, perception::PerceptionOptions{}.pixel_step);
    perception::organisedNormals(cloud);
    perception::transformCloud(cloud, *f.dataset.frames[0].camera_pose);
    const perception::PointCloud fused = perception::voxelFilter({&cloud}, 0.005f);
    surfaces = perception::findSupportSurfaces(fused, Eigen::Vector3d::UnitZ()).size();
  }
  state.counters["surfaces"] = static_cast<double>(surfaces);
}
BENCHMARK(BM_FrameToSupportSurfaces)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(15)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("p90", [](const std::vector<double>& v) {
      std::vector<double> s = v;
      std::sort(s.begin(), s.end());
      return s[static_cast<std::size_t>(0.9 * (s.size() - 1))];
    });

// The fused cloud's outlier removal alone (the fusion stage's largest part), on the frame as
// perceive() fuses it.
void BM_FrameOutlierRemoval(benchmark::State& state) {
  const DefaultFrame& f = defaultFrame();
  perception::PointCloud cloud = perception::subsampleOrganised(f.cloud, perception::PerceptionOptions{}.pixel_step);
  perception::transformCloud(cloud, *f.dataset.frames[0].camera_pose);
  cloud = perception::cropCloud(cloud, {Eigen::Vector3f(-0.6f, -1.2f, -0.6f), Eigen::Vector3f(1.5f, 1.2f, 1.0f)});
  const perception::PointCloud fused = perception::voxelFilter({&cloud}, 0.005f);
  std::size_t kept = 0;
  for (auto _ : state) kept = perception::removeOutliers(fused, 0.005f).size();
  state.counters["points"] = static_cast<double>(fused.size());
  state.counters["kept"] = static_cast<double>(kept);
}
BENCHMARK(BM_FrameOutlierRemoval)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

// A cloud's valid points as PCL's.
pcl::PointCloud<pcl::PointXYZ>::Ptr pclCloudOf(const perception::PointCloud& cloud) {
  auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : cloud.points)
    if (p.allFinite()) out->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return out;
}

// PCL's RANSAC plane (SACSegmentation, refined), as a PCL tutorial runs it; fills `coefficients`
// and returns the number of inliers.
std::size_t pclRansacPlane(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, double threshold, int iterations,
                           pcl::ModelCoefficients& coefficients) {
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(threshold);
  seg.setMaxIterations(iterations);
  seg.setOptimizeCoefficients(true);
  seg.setInputCloud(cloud);
  pcl::PointIndices inliers;
  seg.segment(inliers, coefficients);
  return inliers.indices.size();
}

// What the support-surface stage is measured against: PCL's voxel grid (the same 5 mm) and its
// RANSAC dominant plane (6 mm, our plane tolerance; 500 iterations, refined) on the same frame,
// in WAIST, from the points in memory.
void BM_FramePclVoxelGridRansac(benchmark::State& state) {
  const DefaultFrame& f = defaultFrame();
  perception::PointCloud frame = f.cloud;
  perception::transformCloud(frame, *f.dataset.frames[0].camera_pose);
  const auto cloud = pclCloudOf(frame);
  std::size_t inliers_found = 0;
  for (auto _ : state) {
    auto fused = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setLeafSize(0.005f, 0.005f, 0.005f);
    grid.setInputCloud(cloud);
    grid.filter(*fused);
    pcl::ModelCoefficients coefficients;
    inliers_found = pclRansacPlane(fused, 0.006, 500, coefficients);
  }
  state.counters["plane_points"] = static_cast<double>(inliers_found);
}

// One frame's whole work as perceive() does it for every frame of a recording: the depth image
// decoded, fused into the occupancy map, normals, voxel fusion, outliers, support surfaces,
// obstacles and the unknown space, on a one-frame dataset of the default recording.
void BM_OneFrameToCell(benchmark::State& state) {
  perception::Dataset one = perception::openDataset(kDatasets / "recordings/paper_cell");
  one.frames.resize(1);
  std::size_t obstacles = 0;
  // Each stage's share, in milliseconds a frame (means over the iterations), to see where a
  // change of the pipeline's time goes.
  std::map<std::string, double> stage_ms;
  for (auto _ : state) {
    const perception::PerceivedCell cell = perception::perceive(one);
    obstacles = cell.scene.obstacles.size();
    const perception::PerceptionStats& s = cell.stats;
    stage_ms["read_ms"] += 1e3 * (s.seconds_read - s.seconds_robot_filter);
    stage_ms["crop_ms"] += 1e3 * s.seconds_robot_filter;
    stage_ms["map_ms"] += 1e3 * s.seconds_occupancy;
    stage_ms["fuse_ms"] += 1e3 * s.seconds_fuse;
    stage_ms["surf_ms"] += 1e3 * s.seconds_surfaces;
    stage_ms["obst_ms"] += 1e3 * s.seconds_obstacles;
  }
  state.counters["obstacles"] = static_cast<double>(obstacles);
  for (const auto& [name, ms] : stage_ms) state.counters[name] = ms / static_cast<double>(state.iterations());
}

std::shared_ptr<const geometry::RobotModel> hironx() {
  static const auto robot = geometry::loadRobot(kDatasets / "robots/hironx/hironx.robot.json");
  return robot;
}

// The robot filter on one 640 x 480 frame in WAIST (issue 15: a few ms on one core): at the
// recording's joint angles (arms folded back, the chest in view), and at the named pose "initial",
// the hands over the cage and the box, where most of the frame's points near the robot are the
// cell's and go through the exact shape tests.
void BM_RobotFilterFrame(benchmark::State& state, const char* pose) {
  const DefaultFrame& f = defaultFrame();
  perception::PointCloud frame = f.cloud;
  perception::organisedNormals(frame);
  perception::transformCloud(frame, *f.dataset.frames[0].camera_pose);
  perception::RobotFilterOptions options{hironx()};
  const perception::DatasetRobotFilter recorded(f.dataset, options);
  const Eigen::VectorXd q = pose ? hironx()->namedPose(pose) : recorded.configuration(0);
  const perception::RobotFilter filter(hironx(), options.padding);
  std::size_t removed = 0, kept = 0;
  for (auto _ : state) {
    const perception::PointCloud cell = filter.withoutRobot(frame, q, &removed);
    kept = cell.size();
  }
  state.counters["points"] = static_cast<double>(frame.validCount());
  state.counters["removed"] = static_cast<double>(removed);
  state.counters["kept"] = static_cast<double>(kept);
}
BENCHMARK_CAPTURE(BM_RobotFilterFrame, recorded, nullptr)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(BM_RobotFilterFrame, initial, "initial")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_DefaultDatasetToScene(benchmark::State& state) {
  const fs::path out = fs::temp_directory_path() / "cellplan_bench_scene";
  std::size_t obstacles = 0;
  perception::PerceptionOptions options;  // as `cellplan run` perceives: the robot filtered out
  options.robot_filter.robot = hironx();
  for (auto _ : state) {
    const perception::PerceivedCell cell =
        perception::perceive(perception::openDataset(kDatasets / "recordings/paper_cell"), options);
    perception::writePerceivedCell(cell, out);
    obstacles = cell.scene.obstacles.size();
  }
  state.counters["frames"] = 10;
  state.counters["obstacles"] = static_cast<double>(obstacles);
  fs::remove_all(out);
}
BENCHMARK(BM_FramePclVoxelGridRansac)->Unit(benchmark::kMillisecond)->Repetitions(15)->ReportAggregatesOnly(true);
BENCHMARK(BM_OneFrameToCell)->Unit(benchmark::kMillisecond)->Repetitions(15)->ReportAggregatesOnly(true);
BENCHMARK(BM_DefaultDatasetToScene)->Unit(benchmark::kMillisecond)->Iterations(3);

// The labelled table of an mOSD frame and its least-squares plane (the reference of both methods).
struct MosdFrame {
  perception::PointCloud cloud;
  Eigen::Vector3d normal, centroid;
};
MosdFrame mosd(const std::string& name) {
  MosdFrame m;
  m.cloud = perception::readFrame(perception::openDataset(kShared / "data/kinect/mosd-learn" / (name + ".pcd")), 0);
  std::vector<Eigen::Vector3d> table;
  for (std::size_t i = 0; i < m.cloud.size(); ++i)
    if (m.cloud.points[i].allFinite() && m.cloud.labels[i] >= 1 && m.cloud.labels[i] <= 9)
      table.push_back(m.cloud.points[i].cast<double>());
  m.centroid = Eigen::Vector3d::Zero();
  for (const auto& p : table) m.centroid += p;
  m.centroid /= static_cast<double>(table.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : table) cov += (p - m.centroid) * (p - m.centroid).transpose();
  m.normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
  if (m.normal.dot(-m.centroid) < 0) m.normal = -m.normal;
  return m;
}

void accuracy(benchmark::State& state, const MosdFrame& m, Eigen::Vector3d n, double offset) {
  if (n.dot(m.normal) < 0) n = -n, offset = -offset;
  state.counters["angle_deg"] = std::acos(std::min(1.0, n.normalized().dot(m.normal))) * 180.0 / M_PI;
  state.counters["offset_mm"] = std::abs(n.dot(m.centroid) + offset) * 1000.0;
}

// Ours on a real frame: the whole stage (normals, voxel grid, up from the dominant plane, support surfaces).
void BM_MosdTableOurs(benchmark::State& state, const char* name) {
  if (!fs::exists(kShared / "data/kinect/mosd-learn")) return state.SkipWithError("../shared/data/kinect absent");
  const MosdFrame m = mosd(name);
  perception::FoundSurface table;
  for (auto _ : state) {
    perception::PointCloud cloud = perception::subsampleOrganised(m.cloud, perception::PerceptionOptions{}.pixel_step);
    perception::organisedNormals(cloud);
    const perception::PointCloud fused = perception::voxelFilter({&cloud}, 0.005f);
    const Eigen::Vector3d up = perception::dominantPlaneNormal(fused, Eigen::Vector3f::Zero(), 0.006);
    auto found = perception::findSupportSurfaces(fused, up);
    if (!found.empty()) table = found.front();
  }
  accuracy(state, m, table.surface.normal, table.surface.offset);
}

// The baseline: PCL's SACSegmentation (RANSAC, plane, 1 cm, 1000 iterations, refined) on the
// frame's valid points, as a PCL tutorial would.
void BM_MosdTablePclRansac(benchmark::State& state, const char* name) {
  if (!fs::exists(kShared / "data/kinect/mosd-learn")) return state.SkipWithError("../shared/data/kinect absent");
  const MosdFrame m = mosd(name);
  const auto cloud = pclCloudOf(m.cloud);
  pcl::ModelCoefficients coefficients;
  for (auto _ : state) pclRansacPlane(cloud, 0.01, 1000, coefficients);
  const auto& c = coefficients.values;
  accuracy(state, m, Eigen::Vector3d(c[0], c[1], c[2]), c[3]);
}

// The console's report, keeping each benchmark's median (milliseconds) to compare two of them.
class MedianReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs)
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name == "median")
        medians_[run.run_name.function_name] = run.GetAdjustedRealTime();
    ConsoleReporter::ReportRuns(runs);
  }
  double median(const std::string& name) const {
    const auto it = medians_.find(name);
    return it == medians_.end() ? 0.0 : it->second;
  }

 private:
  std::map<std::string, double> medians_;
};

}  // namespace

int main(int argc, char** argv) {
  // As cellplan itself does (app/src/main.cpp): freed frame buffers stay in the heap.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  for (const char* name : kMosd) {
    benchmark::RegisterBenchmark((std::string("BM_MosdTableOurs/") + name).c_str(), BM_MosdTableOurs, name)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("BM_MosdTablePclRansac/") + name).c_str(), BM_MosdTablePclRansac, name)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double ours = reporter.median("BM_FrameToSupportSurfaces"), pcl = reporter.median("BM_FramePclVoxelGridRansac");
  if (ours > 0 && pcl > 0)
    std::printf(
        "support-surface stage: %.2f ms, PCL voxel grid + RANSAC plane: %.2f ms on the same frame: ratio %.2f (issue "
        "15: at most 1.5)\n",
        ours, pcl, ours / pcl);
  benchmark::Shutdown();
}
