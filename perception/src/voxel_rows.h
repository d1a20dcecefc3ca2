#pragma once
// Points sorted by the voxel of a cubic grid they lie in, for neighbour searches within a few
// voxels: with the points in (z, y, x) voxel order, each row of voxels along x is a run, and the
// neighbours of a run's points within `reach` voxels lie in the (2 reach + 1)^2 runs of the rows
// around it. Walking those runs in step, x ascending, costs a window's comparisons per point over
// memory read in order, rather than a table lookup per neighbouring voxel or a tree's descent per
// point (outlier removal and Euclidean clustering both search this way).
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <utility>
#include <vector>

#include "voxel_hash.h"  // VoxelKeys

namespace cellplan::perception {

class VoxelRows {
 public:
  struct Run {
    std::size_t begin, end;  // in sorted order
  };

  // The points points[index[k]] (every point when `index` is empty), which must be finite.
  VoxelRows(const std::vector<Eigen::Vector3f>& points, const std::vector<std::size_t>& index, float leaf) {
    const VoxelKeys grid(leaf);
    const std::size_t n = index.empty() ? points.size() : index.size();
    std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(n);  // (voxel key: z, y, x from the top bits), k
    for (std::size_t k = 0; k < n; ++k)
      sorted[k] = {grid.keyOf(points[index.empty() ? k : index[k]]), static_cast<std::uint32_t>(k)};
    sortByKey(sorted);
    points_.resize(n);
    x_.resize(n);
    source_.resize(n);
    for (std::size_t r = 0; r < n; ++r) {
      source_[r] = sorted[r].second;
      points_[r] = points[index.empty() ? source_[r] : index[source_[r]]];
      x_[r] = VoxelKeys::xOf(sorted[r].first);
      const std::uint64_t row = VoxelKeys::rowOf(sorted[r].first);
      if (r == 0 || row != VoxelKeys::rowOf(sorted[r - 1].first)) {
        runs_.push_back({r, r});
        row_keys_.push_back(row);
      }
      runs_.back().end = r + 1;
    }
  }

  std::size_t size() const { return points_.size(); }
  const Eigen::Vector3f& point(std::size_t r) const { return points_[r]; }
  int x(std::size_t r) const { return x_[r]; }  // the voxel's x, along its row
  // The point's place in the input: k for points[index[k]], or its index in `points`.
  std::size_t source(std::size_t r) const { return source_[r]; }
  const std::vector<Run>& runs() const { return runs_; }

  // f(run, windows) for every run in order, with `windows` the runs of the rows within `reach`
  // voxels of the run's in y and z, its own included, nearest rows first (a k-nearest search
  // then fills with near points early). Runs are in row order, so the row at each offset is
  // found by a pointer that only moves forward, not by a lookup.
  template <class F>
  void forEachRun(int reach, F f) const {
    struct Offset {
      std::int64_t key;    // added to a row's key
      std::size_t at = 0;  // the first run whose row is not below the offset row of the current run
    };
    std::vector<Offset> offsets;
    for (int ring = 0; ring <= 2 * reach; ++ring)
      for (int dz = -reach; dz <= reach; ++dz)
        for (int dy = -reach; dy <= reach; ++dy)
          if (std::abs(dy) + std::abs(dz) == ring)
            offsets.push_back({static_cast<std::int64_t>(VoxelKeys::offset(VoxelKeys::origin(), 0, dy, dz)) -
                               static_cast<std::int64_t>(VoxelKeys::origin())});
    std::vector<Run> windows;
    for (std::size_t run = 0; run < runs_.size(); ++run) {
      windows.clear();
      for (Offset& o : offsets) {
        const std::uint64_t row = row_keys_[run] + static_cast<std::uint64_t>(o.key);
        while (o.at < runs_.size() && row_keys_[o.at] < row) ++o.at;
        if (o.at < runs_.size() && row_keys_[o.at] == row) windows.push_back(runs_[o.at]);
      }
      f(run, windows);
    }
  }

 private:
  // Sorts (key, k) pairs by key, equal keys by k (as std::sort of the pairs): a cell's voxels
  // span a few hundred per axis, so their keys relative to the lowest fit in a few tens of bits,
  // sorted by radix in three or four passes of 11 bits (five times std::sort's speed here; the
  // sort was a fifth of the outlier removal).
  static void sortByKey(std::vector<std::pair<std::uint64_t, std::uint32_t>>& pairs) {
    if (pairs.empty()) return;
    Eigen::Array3i lo = Eigen::Array3i::Constant(std::numeric_limits<int>::max()), hi = -lo;
    for (const auto& p : pairs) {
      const Eigen::Array3i f = VoxelKeys::fieldsOf(p.first);
      lo = lo.min(f), hi = hi.max(f);
    }
    const Eigen::Array3<std::uint64_t> span = (hi - lo + 1).cast<std::uint64_t>();
    constexpr int kBits = 11, kPasses = 4;  // up to 2^44 voxels in the points' box
    if (static_cast<double>(span.x()) * static_cast<double>(span.y()) * static_cast<double>(span.z()) >
        static_cast<double>(std::uint64_t{1} << (kBits * kPasses))) {
      std::sort(pairs.begin(), pairs.end());
      return;
    }
    // (z, y, x) relative to the lowest, in that order of significance: the keys' order.
    std::vector<std::uint64_t> compact(pairs.size());
    std::uint64_t largest = 0;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const Eigen::Array3<std::uint64_t> f = (VoxelKeys::fieldsOf(pairs[i].first) - lo).cast<std::uint64_t>();
      compact[i] = (f.z() * span.y() + f.y()) * span.x() + f.x();
      largest = std::max(largest, compact[i]);
    }
    std::vector<std::uint32_t> order(pairs.size()), next(pairs.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
    for (int shift = 0; shift < kBits * kPasses && (largest >> shift) > 0; shift += kBits) {
      std::vector<std::uint32_t> start((std::size_t{1} << kBits) + 1, 0);  // stable counting sort on these bits
      for (const std::uint32_t i : order) ++start[(compact[i] >> shift & ((1u << kBits) - 1)) + 1];
      for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
      for (const std::uint32_t i : order) next[start[compact[i] >> shift & ((1u << kBits) - 1)]++] = i;
      order.swap(next);
    }
    std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(pairs.size());
    for (std::size_t r = 0; r < order.size(); ++r) sorted[r] = pairs[order[r]];
    pairs.swap(sorted);
  }

  std::vector<Eigen::Vector3f> points_;
  std::vector<int> x_;
  std::vector<std::size_t> source_;
  std::vector<Run> runs_;
  std::vector<std::uint64_t> row_keys_;  // of each run
};

}  // namespace cellplan::perception
