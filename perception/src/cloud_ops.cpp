#include "perception/cloud_ops.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <utility>

#include "voxel_hash.h"

namespace cellplan::perception {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool finite(const Eigen::Vector3f& p) { return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()); }

}  // namespace

std::size_t PointCloud::validCount() const {
  std::size_t n = 0;
  for (const Eigen::Vector3f& p : points) n += finite(p);
  return n;
}

PointCloud depthToCloud(const std::vector<std::uint16_t>& depth, const CameraIntrinsics& camera) {
  const int w = camera.width, h = camera.height;
  PointCloud cloud;
  cloud.width = w;
  cloud.height = h;
  cloud.points.resize(static_cast<std::size_t>(w) * h);
  // Per-column and per-row ray slopes once, so the per-pixel work is two multiplies.
  std::vector<float> sx(w), sy(h);
  for (int c = 0; c < w; ++c) sx[c] = static_cast<float>((c - camera.cx) / camera.fx);
  for (int r = 0; r < h; ++r) sy[r] = static_cast<float>((r - camera.cy) / camera.fy);
  const float to_metres = static_cast<float>(1.0 / camera.depth_scale);
  const float zmin = static_cast<float>(camera.depth_min), zmax = static_cast<float>(camera.depth_max);
  for (int r = 0; r < h; ++r) {
    const std::uint16_t* row = depth.data() + static_cast<std::size_t>(r) * w;
    Eigen::Vector3f* out = cloud.points.data() + static_cast<std::size_t>(r) * w;
    for (int c = 0; c < w; ++c) {
      const float z = row[c] * to_metres;
      const bool valid = row[c] != 0 && z >= zmin && z <= zmax;
      out[c] = valid ? Eigen::Vector3f(sx[c] * z, sy[r] * z, z) : Eigen::Vector3f(kNaN, kNaN, kNaN);
    }
  }
  return cloud;
}

std::optional<CameraIntrinsics> intrinsicsOf(const PointCloud& cloud) {
  if (!cloud.organised()) return std::nullopt;
  // u = fx * x/z + cx and v = fy * y/z + cy: two straight-line fits.
  double su = 0, sa = 0, saa = 0, sau = 0, sv = 0, sb = 0, sbb = 0, sbv = 0;
  std::size_t n = 0;
  for (int r = 0; r < cloud.height; r += 4)
    for (int c = 0; c < cloud.width; c += 4) {
      const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(r) * cloud.width + c];
      if (!finite(p) || p.z() <= 0) continue;
      const double a = p.x() / p.z(), b = p.y() / p.z();
      su += c, sa += a, saa += a * a, sau += a * c;
      sv += r, sb += b, sbb += b * b, sbv += b * r;
      ++n;
    }
  if (n < 100) return std::nullopt;
  const double dn = static_cast<double>(n);
  CameraIntrinsics k;
  k.width = cloud.width;
  k.height = cloud.height;
  k.fx = (dn * sau - sa * su) / (dn * saa - sa * sa);
  k.cx = (su - k.fx * sa) / dn;
  k.fy = (dn * sbv - sb * sv) / (dn * sbb - sb * sb);
  k.cy = (sv - k.fy * sb) / dn;
  if (!(k.fx > 0 && k.fy > 0)) return std::nullopt;
  return k;
}

PointCloud subsampleOrganised(const PointCloud& cloud, int step) {
  if (step <= 1 || !cloud.organised()) return cloud;
  PointCloud out;
  out.width = (cloud.width + step - 1) / step;
  out.height = (cloud.height + step - 1) / step;
  const bool normals = cloud.hasNormals(), labels = cloud.labels.size() == cloud.size();
  for (int r = 0; r < cloud.height; r += step)
    for (int c = 0; c < cloud.width; c += step) {
      const std::size_t i = static_cast<std::size_t>(r) * cloud.width + c;
      out.points.push_back(cloud.points[i]);
      if (normals) out.normals.push_back(cloud.normals[i]);
      if (labels) out.labels.push_back(cloud.labels[i]);
    }
  return out;
}

void transformCloud(PointCloud& cloud, const geometry::Pose& T_target_source) {
  const Eigen::Matrix3f R = T_target_source.linear().cast<float>();
  const Eigen::Vector3f t = T_target_source.translation().cast<float>();
  for (Eigen::Vector3f& p : cloud.points) p = R * p + t;  // NaN stays NaN
  for (Eigen::Vector3f& n : cloud.normals) n = R * n;
}

PointCloud voxelFilter(const std::vector<const PointCloud*>& clouds, float leaf, std::vector<std::uint32_t>* counts) {
  struct Accumulator {
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    Eigen::Vector3f normal = Eigen::Vector3f::Zero();
    std::uint32_t count = 0;
    std::uint32_t normals = 0;
    std::uint32_t label = 0;
  };
  std::vector<Accumulator> voxels;
  bool labels = true, normals = true;
  std::size_t total = 0;
  for (const PointCloud* c : clouds) {
    labels = labels && c->labels.size() == c->size();
    normals = normals && c->hasNormals();
    total += c->size();
  }
  const VoxelKeys grid(leaf);
  VoxelHash hash(total / 4);  // grown if the voxels outnumber a quarter of the points
  for (const PointCloud* c : clouds) {
    for (std::size_t i = 0; i < c->size(); ++i) {
      const Eigen::Vector3f& p = c->points[i];
      if (!finite(p)) continue;
      const std::uint32_t slot = hash.insert(grid.keyOf(p));
      if (slot == voxels.size()) voxels.emplace_back();
      Accumulator& a = voxels[slot];
      a.sum += p;
      ++a.count;
      if (normals && finite(c->normals[i])) {
        // Normals of one surface agree in sign (all face a camera); a sum keeps their mean direction.
        a.normal += c->normals[i];
        ++a.normals;
      }
      if (labels) a.label = c->labels[i];
    }
  }
  PointCloud out;
  out.points.reserve(voxels.size());
  if (counts) counts->clear();
  for (const Accumulator& a : voxels) {
    out.points.push_back(a.sum / static_cast<float>(a.count));
    if (normals) {
      const float norm = a.normal.norm();
      out.normals.push_back(a.normals > 0 && norm > 1e-6f ? Eigen::Vector3f(a.normal / norm)
                                                          : Eigen::Vector3f(kNaN, kNaN, kNaN));
    }
    if (labels) out.labels.push_back(a.label);
    if (counts) counts->push_back(a.count);
  }
  out.width = static_cast<int>(out.points.size());
  return out;
}

PointCloud removeOutliers(const PointCloud& cloud, float leaf, int k, double stddev) {
  if (cloud.size() <= static_cast<std::size_t>(k)) return cloud;
  // Each point of a voxel-filtered cloud is its voxel's mean and lies in that voxel (the grid is
  // voxelFilter's), so its neighbours are the points of the 5 x 5 x 5 voxels around its own. With
  // the points sorted by voxel (z, y, x), each row of voxels along x is a run; a run and its 25
  // neighbouring runs are walked together, x ascending, so the search costs a window's
  // comparisons per point, over memory read in order, rather than 124 table lookups or a tree's
  // descent per point.
  const VoxelKeys grid(leaf);
  const std::size_t n = cloud.size();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(n);  // (voxel key: z, y, x from the top bits), index
  for (std::size_t i = 0; i < n; ++i) sorted[i] = {grid.keyOf(cloud.points[i]), static_cast<std::uint32_t>(i)};
  std::sort(sorted.begin(), sorted.end());
  std::vector<Eigen::Vector3f> points(n);
  std::vector<int> x(n);
  for (std::size_t r = 0; r < n; ++r) {
    points[r] = cloud.points[sorted[r].second];
    x[r] = VoxelKeys::xOf(sorted[r].first);
  }
  struct Run {
    std::size_t begin, end;  // in sorted order
  };
  std::vector<Run> runs;
  std::unordered_map<std::uint64_t, std::size_t> run_of;  // a row's key (its voxel at x = 0) -> its run
  for (std::size_t r = 0; r < n; ++r) {
    const std::uint64_t row = VoxelKeys::rowOf(sorted[r].first);
    if (r == 0 || row != VoxelKeys::rowOf(sorted[r - 1].first)) {
      run_of.emplace(row, runs.size());
      runs.push_back({r, r});
    }
    runs.back().end = r + 1;
  }

  // A neighbour not found within two voxels is at least that far: counted at 2.5 voxels.
  const float beyond = 2.5f * leaf;
  std::vector<float> mean_distance(n);  // by index in `cloud`
  // The k nearest so far, as squared distances in ascending order: most candidates are farther
  // than the k-th and cost one comparison.
  std::vector<float> nearest(static_cast<std::size_t>(k));
  struct Window {
    std::size_t first, end;  // the part of a neighbouring run not yet left behind
  };
  std::vector<Window> windows;
  for (const Run& run : runs) {
    const std::uint64_t row = VoxelKeys::rowOf(sorted[run.begin].first);
    windows.clear();
    for (int dz = -2; dz <= 2; ++dz)
      for (int dy = -2; dy <= 2; ++dy)
        if (const auto it = run_of.find(VoxelKeys::offset(row, 0, dy, dz)); it != run_of.end())
          windows.push_back({runs[it->second].begin, runs[it->second].end});
    for (std::size_t r = run.begin; r < run.end; ++r) {
      std::size_t found = 0;
      for (Window& w : windows) {
        while (w.first < w.end && x[w.first] < x[r] - 2) ++w.first;
        for (std::size_t j = w.first; j < w.end && x[j] <= x[r] + 2; ++j) {
          if (j == r) continue;
          const float d2 = (points[j] - points[r]).squaredNorm();
          if (found == nearest.size() && d2 >= nearest.back()) continue;
          std::size_t at = found < nearest.size() ? found++ : nearest.size() - 1;
          for (; at > 0 && nearest[at - 1] > d2; --at) nearest[at] = nearest[at - 1];
          nearest[at] = d2;
        }
      }
      float sum = 0;
      for (std::size_t j = 0; j < found; ++j) sum += std::min(std::sqrt(nearest[j]), beyond);
      mean_distance[sorted[r].second] =
          (sum + static_cast<float>(static_cast<std::size_t>(k) - found) * beyond) / static_cast<float>(k);
    }
  }
  double mean = 0, square = 0;
  for (const float m : mean_distance) mean += m, square += static_cast<double>(m) * m;
  mean /= static_cast<double>(n);
  const double deviation = std::sqrt(std::max(0.0, square / static_cast<double>(n) - mean * mean));
  const double limit = mean + stddev * deviation;
  return selectPoints(cloud, [&](std::size_t i) { return mean_distance[i] <= limit; });
}

PointCloud cropCloud(const PointCloud& cloud, const Eigen::AlignedBox3f& box) {
  return selectPoints(cloud, [&](std::size_t i) { return finite(cloud.points[i]) && box.contains(cloud.points[i]); });
}

}  // namespace cellplan::perception
