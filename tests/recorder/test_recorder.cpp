// The dataset recorder (datasets/recorder): the Kinect v1 model against its formulas, the ray
// caster against the pinhole model, the robot in the frames, and the dataset files read back.

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>
#include <set>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/kinematics.h"
#include "geometry/mesh_properties.h"
#include "geometry/scene.h"
#include "perception/dataset.h"
#include "recorder/camera_path.h"
#include "recorder/dataset_writer.h"
#include "recorder/kinect_model.h"
#include "recorder/png_io.h"
#include "recorder/ray_caster.h"
#include "recorder/recording.h"
#include "test_support.h"

namespace cellplan::recorder {
namespace {

namespace fs = std::filesystem;
using geometry::Pose;
using geometry::TriangleMesh;

constexpr double kDeg = std::numbers::pi / 180.0;

// A square of side `size` centred on `centre`, facing along `normal` (two triangles).
TriangleMesh square(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double size) {
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d a = n.unitOrthogonal() * (size / 2);
  const Eigen::Vector3d b = n.cross(a);
  return {{centre - a - b, centre + a - b, centre + a + b, centre - a + b}, {{0, 1, 2}, {0, 2, 3}}};
}

// A closed box between two corners.
TriangleMesh box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  }
  mesh.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return mesh;
}

KinectModel noiseless() {
  KinectModel model;
  model.noise = false;
  return model;
}

// A scratch folder per test, removed afterwards.
class TempDir {
 public:
  TempDir()
      : path_(fs::temp_directory_path() / ("cellplan_recorder_" + std::to_string(::getpid()) + "_" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name())) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string fileBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// The "timestamp rest-of-line" lines of a TUM list, comments skipped.
std::vector<std::pair<double, std::string>> tumLines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::pair<double, std::string>> lines;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double t = 0.0;
    fields >> t;
    std::string rest;
    std::getline(fields >> std::ws, rest);
    lines.emplace_back(t, rest);
  }
  return lines;
}

TEST(KinectModel, QuantisationStepsGrowAsZSquaredAndMatchTheDisparityFormula) {
  const KinectModel model;
  const double fb8 = 525.0 * 0.075 * 8.0;  // z * d with d in 1/8 pixels
  for (const double z : {0.5, 1.0, 2.0, 4.0}) {
    // Every reading is fx b / d for a whole number of 1/8 pixels d.
    const double d = fb8 / quantiseDepth(model, z);
    EXPECT_NEAR(d, std::round(d), 1e-9) << "at " << z << " m";
    // The levels met when sweeping the depth finely are z^2 / (8 fx b) apart, the smooth form of
    // the formula, to within 2% (the step itself changes by +-2% across the +-1% swept).
    std::set<double> levels;
    for (int i = -10000; i <= 10000; ++i) levels.insert(quantiseDepth(model, z * (1.0 + 1e-6 * i)));
    ASSERT_GE(levels.size(), 3u) << "at " << z << " m";
    const double mean_step = (*levels.rbegin() - *levels.begin()) / static_cast<double>(levels.size() - 1);
    EXPECT_NEAR(mean_step, z * z / fb8, 0.02 * z * z / fb8) << "at " << z << " m";
    EXPECT_NEAR(depthStep(model, z), z * z / fb8, 0.01 * z * z / fb8) << "at " << z << " m";
  }
  EXPECT_NEAR(depthStep(model, 1.0), 3.17e-3, 0.02e-3);
  EXPECT_NEAR(depthStep(model, 2.0) / depthStep(model, 1.0), 4.0, 0.04);
  EXPECT_NEAR(depthStep(model, 4.0) / depthStep(model, 2.0), 4.0, 0.04);
}

// The readings' error relative to the model's sigma, over a wall facing the camera at `distance`.
// The wall is turned 10 degrees so that its pixels fall at every phase of the disparity steps:
// a wall exactly square to the camera would sit at one depth, where the quantisation's share of
// the error depends on where that depth falls between two levels.
struct WallError {
  double rms_over_sigma = 0.0;
  double mean_over_sigma = 0.0;
  std::size_t readings = 0;
};
WallError wallError(double distance) {
  const KinectModel model;
  const Eigen::Vector3d normal(-std::sin(10 * kDeg), 0.0, -std::cos(10 * kDeg));
  const RayCaster caster({{"wall", square({0, 0, distance}, normal, 20.0)}});
  const TrueView truth = caster.render(model.intrinsics, Pose::Identity());
  const DepthImage reading = measureDepth(model, truth, 1, 0);
  double sum = 0.0;
  double sum_squares = 0.0;
  WallError error;
  for (std::size_t i = 0; i < reading.pixels.size(); ++i) {
    if (reading.pixels[i] == 0.0) continue;
    const double r = (reading.pixels[i] - truth.depth.pixels[i]) / axialNoiseSigma(model, truth.depth.pixels[i]);
    sum += r;
    sum_squares += r * r;
    ++error.readings;
  }
  error.rms_over_sigma = std::sqrt(sum_squares / static_cast<double>(error.readings));
  error.mean_over_sigma = sum / static_cast<double>(error.readings);
  return error;
}

TEST(KinectModel, NoiseOnAFlatWallAt1And2MetresHasTheModelsStandardDeviation) {
  for (const double distance : {1.0, 2.0}) {
    const WallError error = wallError(distance);
    std::cout << "wall at " << distance << " m: rms error / sigma " << error.rms_over_sigma << ", mean / sigma "
              << error.mean_over_sigma << "\n";
    // Every pixel sees the wall well inside the range and the grazing limit.
    EXPECT_EQ(error.readings, 640u * 480u) << "at " << distance << " m";
    // 300,000 readings: the statistical spread of the estimate is far below the 10% allowed.
    EXPECT_NEAR(error.rms_over_sigma, 1.0, 0.1) << "at " << distance << " m";
    EXPECT_NEAR(error.mean_over_sigma, 0.0, 0.05) << "at " << distance << " m";
  }
}

TEST(KinectModel, NoReadingsBelowHalfAMetreOrBeyondFourMetres) {
  const KinectModel model;
  const int width = 640;
  const int height = 480;
  // Depth rising from 0.4 to 4.6 m across the image, each column 6.6 mm (1.6% at most) deeper
  // than the one before: no depth edges.
  TrueView view{DepthImage(width, height), Image<double>(width, height, 1.0), Image<int>(width, height, 0)};
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) view.depth.at(u, v) = 0.4 + 4.2 * u / (width - 1);
  }
  const DepthImage reading = measureDepth(model, view, 3, 0);
  std::size_t near_none = 0;
  std::size_t far_none = 0;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const double z = reading.at(u, v);
      const double truth = view.depth.at(u, v);
      if (z != 0.0) {
        EXPECT_GE(z, 0.5);
        EXPECT_LE(z, 4.0);
      }
      // Five sigma from the limits the noise cannot carry a reading across.
      if (truth < 0.5 - 5 * axialNoiseSigma(model, 0.5)) near_none += z == 0.0 ? 1 : 0;
      if (truth > 4.0 + 5 * axialNoiseSigma(model, 4.0)) far_none += z == 0.0 ? 1 : 0;
      if (truth > 0.55 && truth < 3.8) {
        EXPECT_GT(z, 0.0) << "at " << truth << " m";
      }
    }
  }
  const auto columnsBelow = [&](double limit) {
    int n = 0;
    for (int u = 0; u < width; ++u) n += view.depth.at(u, 0) < limit ? 1 : 0;
    return n;
  };
  EXPECT_EQ(near_none, static_cast<std::size_t>(columnsBelow(0.5 - 5 * axialNoiseSigma(model, 0.5))) * height);
  EXPECT_EQ(far_none,
            static_cast<std::size_t>(width - columnsBelow(4.0 + 5 * axialNoiseSigma(model, 4.0) + 1e-12)) * height);
  EXPECT_GT(near_none, 0u);
  EXPECT_GT(far_none, 0u);
}

TEST(KinectModel, NoReadingsWhereAPlaneIsSeenAtAGrazingAngle) {
  const KinectModel model = noiseless();
  // A plane turned 80 degrees about the camera's y axis: across the image the rays meet it
  // between about 50 degrees and edge-on.
  const Eigen::Vector3d normal(-std::sin(80 * kDeg), 0.0, -std::cos(80 * kDeg));
  const RayCaster caster({{"plane", square({0, 0, 1.5}, normal, 40.0)}});
  const TrueView truth = caster.render(model.intrinsics, Pose::Identity());
  const DepthImage reading = measureDepth(model, truth, 1, 0);
  std::size_t grazing = 0;
  std::size_t steep = 0;
  for (int v = 1; v + 1 < truth.depth.height; ++v) {
    for (int u = 1; u + 1 < truth.depth.width; ++u) {
      const double z = truth.depth.at(u, v);
      if (z < 0.6 || z > 3.5) continue;
      const double angle = std::acos(truth.cos_incidence.at(u, v)) / kDeg;
      if (angle > 75.5) {
        ++grazing;
        EXPECT_EQ(reading.at(u, v), 0.0) << "at " << angle << " deg";
      } else if (angle < 74.5) {
        ++steep;
        EXPECT_GT(reading.at(u, v), 0.0) << "at " << angle << " deg";
      }
    }
  }
  EXPECT_GT(grazing, 10000u);
  EXPECT_GT(steep, 10000u);
}

TEST(KinectModel, NoReadingsAlongADepthEdge) {
  const KinectModel model = noiseless();
  // A box whose front face (z = 1.5 m) stands half a metre before a wall: a 33% depth jump.
  const RayCaster caster(
      {{"wall", square({0, 0, 2.0}, {0, 0, -1}, 20.0)}, {"box", box({-0.2, -0.2, 1.5}, {0.2, 0.2, 1.7})}});
  const TrueView truth = caster.render(model.intrinsics, Pose::Identity());
  const DepthImage reading = measureDepth(model, truth, 1, 0);
  const auto jumpNear = [&](int u, int v, int radius) {
    for (int dv = -radius; dv <= radius; ++dv) {
      for (int du = -radius; du <= radius; ++du) {
        const int nu = u + du;
        const int nv = v + dv;
        if (nu < 0 || nv < 0 || nu >= truth.depth.width || nv >= truth.depth.height) continue;
        if (std::abs(du) + std::abs(dv) > radius) continue;  // within `radius` 4-neighbour steps
        if (std::abs(truth.depth.at(nu, nv) - truth.depth.at(u, v)) > 0.1) return true;
      }
    }
    return false;
  };
  std::size_t edge_pixels = 0;
  for (int v = 0; v < truth.depth.height; ++v) {
    for (int u = 0; u < truth.depth.width; ++u) {
      if (jumpNear(u, v, 1)) {
        ++edge_pixels;
        EXPECT_EQ(reading.at(u, v), 0.0) << "edge pixel (" << u << ", " << v << ")";
      } else if (!jumpNear(u, v, 2)) {
        EXPECT_GT(reading.at(u, v), 0.0) << "pixel (" << u << ", " << v << ")";
      }
    }
  }
  // The box's outline, 140 pixels a side, on both sides of the edge.
  EXPECT_GT(edge_pixels, 4u * 140u * 2u - 16u);
  // On the middle row, the outline is where the pinhole model puts the box's side (u = 249.5).
  const int v = 240;
  EXPECT_GT(reading.at(248, v), 0.0);
  EXPECT_EQ(reading.at(249, v), 0.0);
  EXPECT_EQ(reading.at(250, v), 0.0);
  EXPECT_GT(reading.at(251, v), 0.0);
}

// A camera somewhere in the world, so that the tests below go through its pose.
Pose someCamera() { return lookAt({1.2, -0.4, 0.8}, {0.3, 0.1, -0.2}); }

TEST(RayCaster, DepthOfAPlaneAtAKnownPoseIsExact) {
  const KinectModel model = noiseless();
  const CameraIntrinsics& camera = model.intrinsics;
  const Pose T_world_camera = someCamera();
  const Eigen::Vector3d p_camera(0.1, -0.05, 1.2);
  const Eigen::Vector3d n_camera = Eigen::Vector3d(0.2, -0.1, -1.0).normalized();
  const TriangleMesh plane = transformed(square(p_camera, n_camera, 10.0), T_world_camera);
  const TrueView truth = RayCaster({{"plane", plane}}).render(camera, T_world_camera);
  const DepthImage reading = measureDepth(model, truth, 1, 0);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d ray = camera.rayThrough(u, v);
      const double expected = n_camera.dot(p_camera) / n_camera.dot(ray);  // ray * z on the plane
      ASSERT_NEAR(truth.depth.at(u, v), expected, 1e-9) << "pixel (" << u << ", " << v << ")";
      ASSERT_NEAR(truth.cos_incidence.at(u, v), std::abs(n_camera.dot(ray.normalized())), 1e-9);
      ASSERT_EQ(truth.surface.at(u, v), 0);
      // With the noise off, a reading is the disparity level of the true depth.
      ASSERT_EQ(reading.at(u, v), quantiseDepth(model, expected)) << "pixel (" << u << ", " << v << ")";
    }
  }
}

TEST(RayCaster, ABoxsSilhouetteLandsWhereThePinholeModelPutsIt) {
  const CameraIntrinsics camera;
  const Pose T_world_camera = someCamera();
  // A 20 cm cube straddling the optical axis, 1.9 m away: only its front face is seen.
  const double half = 0.1;
  const double front = 1.9;
  const TriangleMesh cube = transformed(box({-half, -half, front}, {half, half, front + 0.2}), T_world_camera);
  const TrueView truth = RayCaster({{"cube", cube}}).render(camera, T_world_camera);
  const Eigen::Vector2d lo = camera.project({-half, -half, front});
  const Eigen::Vector2d hi = camera.project({half, half, front});
  std::size_t inside = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const bool expected = u > lo.x() && u < hi.x() && v > lo.y() && v < hi.y();
      ASSERT_EQ(truth.surface.at(u, v) == 0, expected) << "pixel (" << u << ", " << v << ")";
      if (expected) {
        ++inside;
        ASSERT_NEAR(truth.depth.at(u, v), front, 1e-9);
      }
    }
  }
  // The face spans 319.5 +- 27.6 pixels both ways: columns and rows 292..347 and 212..267.
  EXPECT_EQ(inside, 56u * 56u);
}

TEST(CameraPath, LooksAtTheTargetWithTheImageUpright) {
  const CameraIntrinsics camera;
  const Eigen::Vector3d eye(1.25, 0.0, 0.45);
  const Eigen::Vector3d target(0.42, 0.0, -0.2);
  const Pose T_camera_world = lookAt(eye, target).inverse();
  const Eigen::Vector2d centre = camera.project(T_camera_world * target);
  EXPECT_NEAR(centre.x(), camera.cx, 1e-9);
  EXPECT_NEAR(centre.y(), camera.cy, 1e-9);
  // Facing the robot: up in the world is up in the image, the robot's left (+y) on the image's right.
  EXPECT_LT(camera.project(T_camera_world * (target + Eigen::Vector3d(0, 0, 0.1))).y(), camera.cy - 10);
  EXPECT_GT(camera.project(T_camera_world * (target + Eigen::Vector3d(0, 0.1, 0))).x(), camera.cx + 10);
  // The sweep keeps the target in the middle and its height, and spans the arc.
  SweepRequest sweep;
  sweep.frames = 5;
  sweep.arc = 40 * kDeg;
  const std::vector<Pose> poses = sweepArc(sweep);
  ASSERT_EQ(poses.size(), 5u);
  for (const Pose& T : poses) {
    const Eigen::Vector2d p = camera.project(T.inverse() * sweep.target);
    EXPECT_NEAR(p.x(), camera.cx, 1e-9);
    EXPECT_NEAR(p.y(), camera.cy, 1e-9);
    EXPECT_NEAR(T.translation().z(), sweep.eye.z(), 1e-12);
  }
  const Eigen::Vector3d first = poses.front().translation() - sweep.target;
  const Eigen::Vector3d last = poses.back().translation() - sweep.target;
  EXPECT_NEAR(std::atan2(first.head<2>().x() * last.y() - first.y() * last.x(), first.head<2>().dot(last.head<2>())),
              40 * kDeg, 1e-9);
  EXPECT_THROW(lookAt({0, 0, 1}, {0, 0, 0}), geometry::InputError);
}

// The PNG header's bit depth and colour type (0 grey, 2 RGB), read from the file's bytes.
std::pair<int, int> pngFormat(const fs::path& file) {
  const std::string bytes = fileBytes(file);
  if (bytes.size() < 26 || bytes.compare(1, 3, "PNG") != 0 || bytes.compare(12, 4, "IHDR") != 0) return {-1, -1};
  return {static_cast<unsigned char>(bytes[24]), static_cast<unsigned char>(bytes[25])};
}

TEST(DatasetWriter, FilesReadBackInTheTumLayout) {
  const TempDir tmp;
  const KinectModel sensor;
  const fs::path out = tmp.path() / "dataset";
  std::vector<Pose> poses = sweepArc({});
  poses.resize(3);
  {
    DatasetWriter writer(out, sensor);
    for (int i = 0; i < 3; ++i) {
      DepthImage depth(640, 480, 0.0);
      depth.at(10, 20) = 1.0;
      depth.at(11, 20) = 0.5;
      depth.at(12, 20) = 1.2346;  // 6173 units
      depth.at(13, 20) = 4.0 - 0.1 * i;
      ColourImage colour(640, 480, Rgb{10, 20, 30});
      writer.addFrame({1.0 + i / 30.0, poses[i], depth, colour});
    }
    writer.commit();
  }
  EXPECT_FALSE(fs::exists(tmp.path() / "dataset.recording.tmp"));
  const auto depth_lines = tumLines(out / "depth.txt");
  const auto rgb_lines = tumLines(out / "rgb.txt");
  const auto pose_lines = tumLines(out / "groundtruth.txt");
  ASSERT_EQ(depth_lines.size(), 3u);
  ASSERT_EQ(rgb_lines.size(), 3u);
  ASSERT_EQ(pose_lines.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    if (i > 0) {
      EXPECT_GT(depth_lines[i].first, depth_lines[i - 1].first);
    }
    EXPECT_NEAR(depth_lines[i].first, 1.0 + static_cast<double>(i) / 30.0, 1e-6);
    EXPECT_EQ(rgb_lines[i].first, depth_lines[i].first);
    EXPECT_EQ(pose_lines[i].first, depth_lines[i].first);
    EXPECT_EQ(pngFormat(out / depth_lines[i].second), std::make_pair(16, 0)) << depth_lines[i].second;
    EXPECT_EQ(pngFormat(out / rgb_lines[i].second), std::make_pair(8, 2)) << rgb_lines[i].second;
    const DepthImage depth = readDepthPng(out / depth_lines[i].second);
    ASSERT_EQ(depth.width, 640);
    ASSERT_EQ(depth.height, 480);
    EXPECT_EQ(depth.at(10, 20) * 5000.0, 5000.0);
    EXPECT_EQ(depth.at(11, 20) * 5000.0, 2500.0);
    EXPECT_NEAR(depth.at(12, 20) * 5000.0, 6173.0, 1e-9);
    EXPECT_NEAR(depth.at(13, 20), 4.0 - 0.1 * static_cast<double>(i), 1e-9);
    EXPECT_EQ(depth.at(0, 0), 0.0);
    // tx ty tz qx qy qz qw: the camera's pose in WAIST.
    std::istringstream fields(pose_lines[i].second);
    Eigen::Vector3d t;
    Eigen::Quaterniond q;
    fields >> t.x() >> t.y() >> t.z() >> q.x() >> q.y() >> q.z() >> q.w();
    ASSERT_TRUE(fields) << pose_lines[i].second;
    EXPECT_NEAR((t - poses[i].translation()).norm(), 0.0, 1e-8);
    EXPECT_NEAR(geometry::rotationDistance(q.toRotationMatrix(), poses[i].linear()), 0.0, 1e-8);
  }
  const std::string camera = fileBytes(out / "camera.yaml");
  EXPECT_TRUE(camera.starts_with("format: cellplan.camera\nversion: 1\nwidth: 640\nheight: 480\nfx: 525.0\n"))
      << camera;
  EXPECT_NE(camera.find("\ndepth_scale: 5000.0 "), std::string::npos) << camera;
  EXPECT_NE(camera.find("\nworld_pose: {xyz: [0, 0, 0], quaternion: [0, 0, 0, 1]}\n"), std::string::npos) << camera;
}

TEST(DatasetWriter, AnUnfinishedDatasetLeavesTheOldOneAndNoTraces) {
  const TempDir tmp;
  const fs::path out = tmp.path() / "dataset";
  const auto writeOne = [&](bool commit) {
    DatasetWriter writer(out, KinectModel{});
    writer.addFrame({1.0, Pose::Identity(), DepthImage(640, 480), ColourImage(640, 480)});
    if (commit) writer.commit();
  };
  writeOne(true);
  const std::string before = fileBytes(out / "groundtruth.txt");
  writeOne(false);
  EXPECT_EQ(fileBytes(out / "groundtruth.txt"), before);
  EXPECT_FALSE(fs::exists(tmp.path() / "dataset.recording.tmp"));
  // A folder that is not a dataset is never replaced.
  fs::create_directories(tmp.path() / "documents");
  std::ofstream(tmp.path() / "documents" / "notes.txt") << "keep me\n";
  EXPECT_THROW(DatasetWriter(tmp.path() / "documents", KinectModel{}), geometry::InputError);
  EXPECT_TRUE(fs::exists(tmp.path() / "documents" / "notes.txt"));
}

// The paper cell with the task's box in the right cage: two frames, to keep the test short.
RecordingRequest paperCell(const fs::path& out, std::uint64_t seed) {
  RecordingRequest request;
  request.scene = test::datasetsDir() / "cells/paper_cell/scene.json";
  request.objects = {
      {test::datasetsDir() / "objects/box_5x5x10.obj", {0.28, -0.28, -0.175}, {0, std::numbers::pi / 2, 0}}};
  request.output = out;
  request.sweep.frames = 2;
  request.seed = seed;
  return request;
}

TEST(Recording, TheSameSeedGivesIdenticalImages) {
  const TempDir tmp;
  std::ostringstream progress;
  record(paperCell(tmp.path() / "a", 7), progress);
  record(paperCell(tmp.path() / "b", 7), progress);
  record(paperCell(tmp.path() / "c", 8), progress);
  EXPECT_NE(progress.str().find("frame 2/2"), std::string::npos) << progress.str();
  const auto files = tumLines(tmp.path() / "a" / "depth.txt");
  ASSERT_EQ(files.size(), 2u);
  for (const auto& [t, depth] : files) {
    EXPECT_EQ(fileBytes(tmp.path() / "a" / depth), fileBytes(tmp.path() / "b" / depth)) << depth;
    EXPECT_NE(fileBytes(tmp.path() / "a" / depth), fileBytes(tmp.path() / "c" / depth)) << depth;
    const std::string rgb = "rgb/" + fs::path(depth).filename().string();
    EXPECT_EQ(fileBytes(tmp.path() / "a" / rgb), fileBytes(tmp.path() / "b" / rgb)) << rgb;
  }
  // The ground truth is there, and the scene copy reads as the original.
  const geometry::Scene copy = geometry::readScene(tmp.path() / "a" / "ground_truth" / "scene.json");
  const geometry::Scene original = geometry::readScene(paperCell("", 0).scene);
  EXPECT_EQ(copy.obstacles.size(), original.obstacles.size());
  EXPECT_EQ(copy.support_surfaces.size(), original.support_surfaces.size());
  EXPECT_TRUE(fs::exists(tmp.path() / "a" / "ground_truth" / "box_5x5x10.obj"));
  EXPECT_NE(fileBytes(tmp.path() / "a" / "ground_truth" / "objects.json").find("\"cellplan.objects\""),
            std::string::npos);
}

TEST(RayCaster, TheRobotsLinksAreClosedSurfacesWhereForwardKinematicsPutsThem) {
  const auto robot = test::hironx();
  const Eigen::VectorXd q = robot->namedPose("initial");
  const std::vector<Surface> links = robotSurfaces(*robot, q);
  std::size_t with_shapes = 0;
  for (const auto& l : robot->links()) with_shapes += !l.collision.empty();
  ASSERT_EQ(links.size(), with_shapes);
  for (const Surface& link : links) {
    const geometry::MeshCheck check = geometry::checkMesh(link.mesh);
    EXPECT_EQ(check.boundary_edges + check.misoriented_edges, 0u) << link.id;
  }
  // The right wrist's box (5 x 10 x 7 cm about a point 1 cm behind its link's origin): its eight
  // corners half its diagonal from where FK puts that point.
  const auto wrist =
      std::find_if(links.begin(), links.end(), [](const Surface& s) { return s.id == "RARM_JOINT5_Link"; });
  ASSERT_NE(wrist, links.end());
  ASSERT_EQ(wrist->mesh.vertices.size(), 8u);
  const Eigen::Vector3d centre =
      geometry::linkPose(*robot, robot->linkNamed("RARM_JOINT5_Link"), q) * Eigen::Vector3d(-0.01, 0, 0);
  for (const auto& v : wrist->mesh.vertices)
    EXPECT_NEAR((v - centre).norm(), Eigen::Vector3d(0.05, 0.1, 0.07).norm() / 2, 1e-9);
}

TEST(Recording, TheRobotIsInTheFramesAndItsJointAnglesBeside) {
  const TempDir tmp;
  RecordingRequest request = paperCell(tmp.path() / "robot", 1);
  request.robot = RobotInCell{test::hironxDescription(), "initial"};
  std::ostringstream progress;
  record(request, progress);
  // joint_states.txt: one sample per frame, at its timestamp, the robot's named pose.
  const perception::Dataset d = perception::openDataset(request.output);
  ASSERT_TRUE(d.joint_states);
  const auto q = perception::jointConfigurations(*d.joint_states, *test::hironx());
  ASSERT_EQ(q.size(), d.frames.size());
  for (std::size_t f = 0; f < d.frames.size(); ++f) {
    EXPECT_EQ(*d.frames[f].joint_state, f);
    EXPECT_EQ(d.joint_states->samples[f].timestamp, d.frames[f].timestamp);
    EXPECT_LT((q[f] - test::hironx()->namedPose("initial")).cwiseAbs().maxCoeff(), 1e-9);  // 10 significant digits
  }
  // The readings where the robot's links, cast alone, are what the ray meets: a fifth of them.
  const RayCaster robot_alone(robotSurfaces(*test::hironx(), q[0]));
  const TrueView truth = robot_alone.render(d.camera->intrinsics, *d.frames[0].camera_pose);
  const DepthImage reading = readDepthPng(d.frames[0].file);
  std::size_t readings = 0, of_robot = 0;
  for (std::size_t i = 0; i < reading.pixels.size(); ++i) {
    if (reading.pixels[i] <= 0) continue;
    ++readings;
    of_robot += truth.depth.pixels[i] > 0 && std::abs(reading.pixels[i] - truth.depth.pixels[i]) < 0.01;
  }
  std::printf("[ recording ] %zu of %zu readings (%.1f%%) of the robot at 'initial'\n", of_robot, readings,
              100.0 * static_cast<double>(of_robot) / static_cast<double>(readings));
  EXPECT_GT(static_cast<double>(of_robot), 0.1 * static_cast<double>(readings));
}

// The request is refused with an InputError whose message names `named`, and writes nothing.
void expectRefusedNaming(const RecordingRequest& request, const std::string& named) {
  std::ostringstream progress;
  try {
    record(request, progress);
    FAIL() << "expected an InputError";
  } catch (const geometry::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(request.output));
}

TEST(Recording, ARobotPoseItDoesNotHaveIsAnInputErrorNamingIt) {
  const TempDir tmp;
  RecordingRequest request = paperCell(tmp.path() / "out", 1);
  request.robot = RobotInCell{test::hironxDescription(), "dancing"};
  expectRefusedNaming(request, "no named pose 'dancing'");
}

TEST(Recording, ABadScenePathIsAnInputErrorNamingIt) {
  const TempDir tmp;
  RecordingRequest request = paperCell(tmp.path() / "out", 1);
  request.scene = tmp.path() / "no_such_scene.json";
  expectRefusedNaming(request, "no_such_scene.json");
}

}  // namespace
}  // namespace cellplan::recorder
