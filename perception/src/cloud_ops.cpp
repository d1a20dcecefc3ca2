#include "perception/cloud_ops.h"

#include <algorithm>
#ifdef __SSE2__
#include <emmintrin.h>
#endif
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "geometry/errors.h"
#include "voxel_hash.h"
#include "voxel_rows.h"

namespace cellplan::perception {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool finite(const Eigen::Vector3f& p) { return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()); }

// The smallest squared distances of a stream, ascending, in kMaxOutlierNeighbours places that
// start at a ceiling. Each value is merged in by a min and a max per place, place i becoming
// min(place i, max(value, place i - 1)), with no branch: kept sorted by shifting, the 12 nearest
// of a point's 30-odd candidates mispredict a branch at nearly every candidate. With SSE2 (every
// x86-64) four places a step.
class NearestSquares {
 public:
  explicit NearestSquares(float ceiling) {
#ifdef __SSE2__
    for (__m128& v : v_) v = _mm_set1_ps(ceiling);
#else
    std::fill(std::begin(p_), std::end(p_), ceiling);
#endif
  }
  void add(float d2) {
#ifdef __SSE2__
    const __m128 d = _mm_set1_ps(d2);
    __m128 previous = _mm_set1_ps(-std::numeric_limits<float>::infinity());  // place -1
    for (__m128& v : v_) {
      // (previous[3], v[0], v[1], v[2]): each place's predecessor.
      const __m128 t = _mm_shuffle_ps(previous, v, _MM_SHUFFLE(0, 0, 3, 3));
      const __m128 before = _mm_shuffle_ps(t, v, _MM_SHUFFLE(2, 1, 2, 0));
      previous = v;
      v = _mm_min_ps(v, _mm_max_ps(d, before));
    }
#else
    for (int i = kMaxOutlierNeighbours - 1; i > 0; --i) p_[i] = std::min(p_[i], std::max(d2, p_[i - 1]));
    p_[0] = std::min(p_[0], d2);
#endif
  }
  float operator[](int i) const {
#ifdef __SSE2__
    alignas(16) float places[kMaxOutlierNeighbours];
    for (int j = 0; j < kMaxOutlierNeighbours / 4; ++j) _mm_store_ps(places + 4 * j, v_[j]);
    return places[i];
#else
    return p_[i];
#endif
  }
  float sumOfRoots(int k) const {  // of the k smallest
    float sum = 0;
    for (int i = 0; i < k; ++i) sum += std::sqrt((*this)[i]);
    return sum;
  }

 private:
#ifdef __SSE2__
  __m128 v_[kMaxOutlierNeighbours / 4];
#else
  float p_[kMaxOutlierNeighbours];
#endif
};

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
  if (k < 1 || k > kMaxOutlierNeighbours)
    throw geometry::InputError("outlier removal: k must be 1 to " + std::to_string(kMaxOutlierNeighbours));
  if (cloud.size() <= static_cast<std::size_t>(k)) return cloud;
  // Each point of a voxel-filtered cloud is its voxel's mean and lies in that voxel (the grid is
  // voxelFilter's), so its neighbours within two voxels are among the points of the 5 x 5 x 5
  // voxels around its own: the 25 rows around its row, walked in step (VoxelRows).
  const VoxelRows rows(cloud.points, {}, leaf);
  const std::size_t n = cloud.size();
  // A neighbour not found within two voxels is at least that far: counted at 2.5 voxels. So is
  // one found farther than that, which therefore need not be kept.
  const float beyond = 2.5f * leaf, beyond2 = beyond * beyond;
  std::vector<float> mean_distance(n);  // by index in `cloud`
  // The k nearest so far, those not yet found at `beyond`.
  rows.forEachRun(2, [&](std::size_t run, std::vector<VoxelRows::Run>& windows) {
    for (std::size_t r = rows.runs()[run].begin; r < rows.runs()[run].end; ++r) {
      const int x = rows.x(r);
      const Eigen::Vector3f& p = rows.point(r);
      NearestSquares nearest(beyond2);
      for (VoxelRows::Run& w : windows) {  // each's part not yet left behind
        while (w.begin < w.end && rows.x(w.begin) < x - 2) ++w.begin;
        for (std::size_t j = w.begin; j < w.end && rows.x(j) <= x + 2; ++j)
          if (j != r) nearest.add((rows.point(j) - p).squaredNorm());
      }
      mean_distance[rows.source(r)] = nearest.sumOfRoots(k) / static_cast<float>(k);
    }
  });
  double mean = 0, square = 0;
  for (const float m : mean_distance) mean += m, square += static_cast<double>(m) * m;
  mean /= static_cast<double>(n);
  const double deviation = std::sqrt(std::max(0.0, square / static_cast<double>(n) - mean * mean));
  const double limit = mean + stddev * deviation;
  return selectPoints(cloud, [&](std::size_t i) { return mean_distance[i] <= limit; });
}

// Neighbours are sought on a grid of edge `tolerance` (VoxelRows, the rows around a point's) and
// joined by union-find: PCL's tree search opens an OpenMP region per query, which cost more than
// the search itself (two thirds of the obstacle stage on a frame).
std::vector<std::vector<std::size_t>> euclideanClusters(const PointCloud& cloud, const std::vector<std::size_t>& idx,
                                                        double tolerance, int min_points) {
  if (idx.empty() || idx.size() < static_cast<std::size_t>(min_points)) return {};
  const VoxelRows rows(cloud.points, idx, static_cast<float>(tolerance));
  std::vector<std::uint32_t> parent(rows.size());
  std::iota(parent.begin(), parent.end(), 0u);
  const auto root = [&](std::uint32_t r) {
    while (parent[r] != r) r = parent[r] = parent[parent[r]];
    return r;
  };
  const float tolerance2 = static_cast<float>(tolerance * tolerance);
  rows.forEachRun(1, [&](std::size_t run, std::vector<VoxelRows::Run>& windows) {
    for (std::size_t r = rows.runs()[run].begin; r < rows.runs()[run].end; ++r) {
      const int x = rows.x(r);
      for (VoxelRows::Run& w : windows) {
        while (w.begin < w.end && rows.x(w.begin) < x - 1) ++w.begin;
        // Each pair once: the partner later in the sorted order.
        for (std::size_t j = std::max(w.begin, r + 1); j < w.end && rows.x(j) <= x + 1; ++j)
          if ((rows.point(j) - rows.point(r)).squaredNorm() < tolerance2) {
            const std::uint32_t a = root(static_cast<std::uint32_t>(r)), b = root(static_cast<std::uint32_t>(j));
            if (a != b) parent[std::max(a, b)] = std::min(a, b);
          }
      }
    }
  });
  // Members as places in `idx`, ascending, as PCL gives them.
  std::vector<std::vector<std::size_t>> members(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) members[root(static_cast<std::uint32_t>(r))].push_back(rows.source(r));
  std::vector<std::vector<std::size_t>> clusters;
  for (std::vector<std::size_t>& m : members)
    if (m.size() >= static_cast<std::size_t>(min_points)) {
      std::sort(m.begin(), m.end());
      clusters.push_back(std::move(m));
    }
  std::sort(clusters.begin(), clusters.end(), [](const std::vector<std::size_t>& a, const std::vector<std::size_t>& b) {
    return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
  });
  for (std::vector<std::size_t>& c : clusters)
    for (std::size_t& k : c) k = idx[k];
  return clusters;
}

PointCloud cropCloud(const PointCloud& cloud, const Eigen::AlignedBox3f& box) {
  return selectPoints(cloud, [&](std::size_t i) { return finite(cloud.points[i]) && box.contains(cloud.points[i]); });
}

}  // namespace cellplan::perception
