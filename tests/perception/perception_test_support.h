#pragma once
// What the perception tests share: the fixture over the rendered recordings, and plane fits and
// polygon areas computed independently of the code under test (plain least squares and
// rasterisation), to compare its answers with.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "geometry/polygon2d.h"
#include "geometry/scene.h"
#include "test_support.h"

namespace cellplan::test {

struct Plane {
  Eigen::Vector3d normal;
  Eigen::Vector3d centroid;
  double offset() const { return -normal.dot(centroid); }
};

inline Plane leastSquaresPlane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& towards) {
  Plane p{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (const auto& q : points) p.centroid += q;
  p.centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& q : points) cov += (q - p.centroid) * (q - p.centroid).transpose();
  p.normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
  if (p.normal.dot(towards) < 0) p.normal = -p.normal;
  return p;
}

inline double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

// Points in a support surface's own 2-D frame (the one its polygon2d() uses).
inline std::vector<Eigen::Vector2d> onSurface(const geometry::SupportSurface& s,
                                              const std::vector<Eigen::Vector3d>& points) {
  const geometry::Pose T = s.frameAt(Eigen::Vector3d::Zero(), 0.0).inverse();
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : points) out.push_back((T * p).head<2>());
  return out;
}

// The area of the cells of a `cell` grid holding at least one of the points.
inline double coveredArea(const std::vector<Eigen::Vector2d>& points, double cell) {
  std::set<std::pair<long, long>> cells;
  for (const auto& p : points)
    cells.insert({std::lround(std::floor(p.x() / cell)), std::lround(std::floor(p.y() / cell))});
  return static_cast<double>(cells.size()) * cell * cell;
}

// Tests over the rendered default recordings (datasets/recordings/NAME), skipped when one is
// not recorded.
class RecordingTest : public ::testing::TestWithParam<const char*> {
 protected:
  std::filesystem::path dir() const { return datasetsDir() / "recordings" / GetParam(); }
  void SetUp() override {
    if (!std::filesystem::exists(dir() / "depth.txt")) GTEST_SKIP() << dir() << " not recorded";
  }
};

}  // namespace cellplan::test
