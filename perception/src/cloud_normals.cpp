// The normals of a cloud (cloud_ops.h): from an organised frame's pixel grid (OpenCV's box filter),
// or from any cloud's nearest neighbours (PCL). A file of their own, so that reading a dataset
// (cloud_ops.cpp) does not link either library.
#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "pcl_conversions.h"
#include "perception/cloud_ops.h"

namespace cellplan::perception {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

}  // namespace

void organisedNormals(PointCloud& cloud, float smoothing, float max_depth_change) {
  // The points smoothed by a box filter over the valid pixels (sums of points and of counts),
  // then the normal from the smoothed neighbours `step` pixels away either side: the average
  // 3-D gradient, done with OpenCV's box filter rather than PCL's integral images, which
  // allocate and clear a full-size buffer per call and cost ten times as much here.
  const int w = cloud.width, h = cloud.height;
  cv::Mat sum(h, w, CV_32FC3), count(h, w, CV_32F);
  for (int r = 0; r < h; ++r) {
    auto* ps = sum.ptr<cv::Vec3f>(r);
    auto* pc = count.ptr<float>(r);
    for (int c = 0; c < w; ++c) {
      const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(r) * w + c];
      const bool ok = p.allFinite();
      ps[c] = ok ? cv::Vec3f(p.x(), p.y(), p.z()) : cv::Vec3f(0, 0, 0);
      pc[c] = ok ? 1.0f : 0.0f;
    }
  }
  const int k = std::max(1, static_cast<int>(std::lround(smoothing)));
  cv::boxFilter(sum, sum, -1, cv::Size(k, k), cv::Point(-1, -1), false);
  cv::boxFilter(count, count, -1, cv::Size(k, k), cv::Point(-1, -1), false);
  const int step = std::max(1, k / 2);
  const float min_count = 0.5f * static_cast<float>(k * k);
  // Each pixel's mean once (each is a neighbour of four pixels), NaN where too few are valid.
  for (int r = 0; r < h; ++r) {
    auto* ps = sum.ptr<cv::Vec3f>(r);
    const auto* pc = count.ptr<float>(r);
    for (int c = 0; c < w; ++c) {
      const Eigen::Vector3f m = Eigen::Vector3f(ps[c][0], ps[c][1], ps[c][2]) / pc[c];
      ps[c] = pc[c] < min_count ? cv::Vec3f(kNaN, kNaN, kNaN) : cv::Vec3f(m.x(), m.y(), m.z());
    }
  }
  const auto mean = [&](int r, int c, Eigen::Vector3f& out) {
    const cv::Vec3f& m = sum.at<cv::Vec3f>(r, c);
    out = Eigen::Vector3f(m[0], m[1], m[2]);
    return !std::isnan(m[0]);
  };
  cloud.normals.assign(cloud.size(), Eigen::Vector3f(kNaN, kNaN, kNaN));
  for (int r = step; r < h - step; ++r)
    for (int c = step; c < w - step; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * w + c;
      const Eigen::Vector3f& p = cloud.points[i];
      if (!p.allFinite()) continue;
      Eigen::Vector3f left, right, up, down;
      if (!mean(r, c - step, left) || !mean(r, c + step, right) || !mean(r - step, c, up) || !mean(r + step, c, down))
        continue;
      const float limit = max_depth_change * p.z();
      if (std::abs(left.z() - p.z()) > limit || std::abs(right.z() - p.z()) > limit ||
          std::abs(up.z() - p.z()) > limit || std::abs(down.z() - p.z()) > limit)
        continue;  // across a depth jump: the window mixes two surfaces
      Eigen::Vector3f n = (right - left).cross(down - up);
      const float norm = n.norm();
      if (norm < 1e-12f) continue;
      n /= norm;
      if (n.dot(p) > 0) n = -n;  // face the camera
      cloud.normals[i] = n;
    }
}

void searchNormals(PointCloud& cloud, const Eigen::Vector3f& viewpoint, int k) {
  PointCloud valid = selectPoints(cloud, [&](std::size_t i) { return cloud.points[i].allFinite(); });
  auto pcl_cloud = toPcl(valid);
  pcl::PointCloud<pcl::Normal> normals;
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimator;
  estimator.setInputCloud(pcl_cloud);
  estimator.setKSearch(k);
  estimator.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
  estimator.compute(normals);
  valid.normals.resize(valid.size());
  for (std::size_t i = 0; i < valid.size(); ++i) valid.normals[i] = normals[i].getNormalVector3fMap();
  cloud = std::move(valid);
}

}  // namespace cellplan::perception
