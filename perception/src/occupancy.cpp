#include "perception/occupancy.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>

#include "geometry/errors.h"

namespace cellplan::perception {
namespace {

// OctoMap's default sensor model, so that the map means what an OctoMap user expects: a hit
// (probability 0.7) and a miss (0.4) in log-odds, clamped to [0.12, 0.97], occupied above 0.5.
constexpr float kHitLogOdds = 0.847298f;
constexpr float kMissLogOdds = -0.405465f;
constexpr float kMinLogOdds = -1.99243f;
constexpr float kMaxLogOdds = 3.47610f;

// One frame's marks on a voxel.
constexpr unsigned char kPassed = 1;    // a ray crossed it
constexpr unsigned char kHit = 2;       // a cell reading ended in it
constexpr unsigned char kCastEnd = 4;   // the ray to a reading in it was cast
constexpr unsigned char kCastExit = 8;  // the ray through it out of the region was cast

constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();

// The parameters t in [0, 1] of a + t (b - a) inside `box`, or nothing.
std::optional<std::pair<double, double>> clipToBox(const Eigen::Vector3d& a, const Eigen::Vector3d& d,
                                                   const Eigen::AlignedBox3d& box) {
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (a[k] < box.min()[k] || a[k] > box.max()[k]) return std::nullopt;
      continue;
    }
    double lo = (box.min()[k] - a[k]) / d[k], hi = (box.max()[k] - a[k]) / d[k];
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo);
    t1 = std::min(t1, hi);
  }
  if (t0 > t1) return std::nullopt;
  return std::pair{t0, t1};
}

}  // namespace

OccupancyMap::OccupancyMap(const Eigen::AlignedBox3d& region, double resolution) : edge_(resolution), region_(region) {
  if (!(resolution > 0) || region.isEmpty())
    throw geometry::InputError("occupancy map: an empty region or a resolution that is not positive");
  grid_ = gridOf(region);
  const std::size_t n = static_cast<std::size_t>(grid_.n.prod());
  log_odds_.assign(n, kUnknown);
  scratch_.assign(n, 0);
}

OccupancyMap::Grid OccupancyMap::gridOf(const Eigen::AlignedBox3d& region) const {
  // Aligned with OctoMap's voxels, whose faces lie at whole multiples of the resolution.
  Grid g;
  g.edge = edge_;
  const Eigen::Vector3d lo = (region.min() / edge_).array().floor().matrix() * edge_;
  const Eigen::Vector3d hi = (region.max() / edge_).array().ceil().matrix() * edge_;
  g.origin = lo;
  g.n = ((hi - lo) / edge_).array().round().cast<int>().max(0).matrix();
  return g;
}

std::size_t OccupancyMap::voxelOf(const Eigen::Vector3d& p) const {
  // Inside the grid the voxel is the truncation of q, which is its floor there and cheaper (this
  // runs for every reading, and then for every voxel a ray reaches). NaN is outside.
  const Eigen::Vector3d q = (p - grid_.origin) / edge_;
  if (!((q.array() >= 0).all() && (q.array() < grid_.n.cast<double>().array()).all())) return kOutside;
  const Eigen::Vector3i v = q.cast<int>();
  return grid_.index(v.x(), v.y(), v.z());
}

Space OccupancyMap::at(const Eigen::Vector3d& p) const {
  const std::size_t i = voxelOf(p);
  return i != kOutside ? stateOf(log_odds_[i]) : Space::Unknown;
}

void OccupancyMap::castRay(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool to_end) {
  // Amanatides and Woo's voxel walk along the segment, in its parameter t in [0, 1].
  const Eigen::Vector3d d = b - a;
  const Eigen::AlignedBox3d box(grid_.origin, grid_.origin + edge_ * grid_.n.cast<double>());
  const auto span = clipToBox(a, d, box);
  if (!span) return;
  const Eigen::Vector3d last = (grid_.n.array() - 1).cast<double>();
  const auto voxelAt = [&](double t) {  // floor(q) clamped to the grid, as a truncation (voxelOf)
    const Eigen::Vector3d q = ((a + t * d - grid_.origin) / edge_).cwiseMax(0.0).cwiseMin(last);
    return Eigen::Vector3i(q.cast<int>());
  };
  const Eigen::Vector3i v = voxelAt(span->first), end = voxelAt(span->second);
  // Each axis has |end - v| steps to make. The walk takes, of the axes with steps left, the one
  // whose next boundary the segment crosses first, so it ends in end's voxel after their sum of
  // steps, and never leaves the grid (v and end are in it).
  int steps = 0;
  std::ptrdiff_t stride[3];  // a step along an axis moves the voxel's index by this
  Eigen::Vector3i left;
  Eigen::Vector3d t_max, t_delta;
  const std::ptrdiff_t axis_stride[3] = {1, grid_.n.x(), static_cast<std::ptrdiff_t>(grid_.n.x()) * grid_.n.y()};
  for (int k = 0; k < 3; ++k) {
    const int step = end[k] > v[k] ? 1 : end[k] < v[k] ? -1 : 0;
    left[k] = std::abs(end[k] - v[k]);
    steps += left[k];
    stride[k] = step * axis_stride[k];
    t_max[k] = t_delta[k] = std::numeric_limits<double>::infinity();
    if (step == 0 || d[k] == 0) continue;  // (d = 0 with a step: a rounding at the region's face)
    const double boundary = grid_.origin[k] + (v[k] + (step > 0 ? 1 : 0)) * edge_;
    t_max[k] = (boundary - a[k]) / d[k];
    t_delta[k] = edge_ / std::abs(d[k]);
  }
  std::size_t index = grid_.index(v.x(), v.y(), v.z());
  for (; steps > 0; --steps) {
    scratch_[index] |= kPassed;
    int k = left[0] > 0 ? 0 : left[1] > 0 ? 1 : 2;
    for (int j = k + 1; j < 3; ++j)
      if (left[j] > 0 && t_max[j] < t_max[k]) k = j;
    index += stride[k];
    t_max[k] += t_delta[k];
    --left[k];
  }
  if (!to_end) scratch_[index] |= kPassed;
}

void OccupancyMap::insertFrame(const PointCloud& frame, const PointCloud& occupying, const Eigen::Vector3d& origin) {
  const Eigen::AlignedBox3d box(grid_.origin, grid_.origin + edge_ * grid_.n.cast<double>());
  const auto centreOf = [&](std::size_t i) {
    const int x = static_cast<int>(i % grid_.n.x()), y = static_cast<int>(i / grid_.n.x() % grid_.n.y());
    return grid_.centre(x, y, static_cast<int>(i / (static_cast<std::size_t>(grid_.n.x()) * grid_.n.y())));
  };
  // Many pixels end in one voxel: one ray per voxel a reading ended in, to its centre (OctoMap's
  // "discretized" insertion), and one per voxel a ray left the region through. `mark` is set on
  // the reading's voxel (kHit for an occupying reading).
  const auto cast = [&](const Eigen::Vector3f& p, unsigned char mark) {
    if (!p.allFinite()) return;
    const Eigen::Vector3d end = p.cast<double>();
    if (const std::size_t i = voxelOf(end); i != kOutside) {
      scratch_[i] |= mark;
      if (scratch_[i] & kCastEnd) return;
      scratch_[i] |= kCastEnd;
      castRay(origin, centreOf(i), true);
      return;
    }
    const Eigen::Vector3d d = end - origin;
    const auto span = clipToBox(origin, d, box);
    if (!span) return;
    const Eigen::Vector3d exit = origin + (span->second - 1e-9) * d;
    const std::size_t i = voxelOf(exit);
    if (i == kOutside || (scratch_[i] & kCastExit)) return;
    scratch_[i] |= kCastExit;
    castRay(origin, centreOf(i), false);
  };
  for (const Eigen::Vector3f& p : occupying.points) cast(p, kHit);
  for (const Eigen::Vector3f& p : frame.points) cast(p, 0);
  // A voxel some reading ended in is occupied even where another ray passed through it (the
  // ray grazed the surface's voxel): OctoMap's own rule for one scan.
  // The marked voxels are found by scanning the marks eight at a time: most are clear, and a
  // list of them kept while marking cost more (a branch and a write at each of a ray's steps).
  const std::size_t n = scratch_.size();
  for (std::size_t w = 0; w < n; w += 8) {
    std::uint64_t word = 0;
    if (w + 8 <= n) std::memcpy(&word, scratch_.data() + w, 8);
    if (w + 8 <= n && word == 0) continue;
    for (std::size_t i = w; i < std::min(w + 8, n); ++i) {
      const unsigned char s = scratch_[i];
      scratch_[i] = 0;
      if (!(s & (kHit | kPassed))) continue;
      float& l = log_odds_[i];
      l = std::clamp((std::isnan(l) ? 0.0f : l) + ((s & kHit) ? kHitLogOdds : kMissLogOdds), kMinLogOdds, kMaxLogOdds);
    }
  }
}

void OccupancyMap::rowStates(const Eigen::Vector3i& shift, int y, int z, int x0, int x1, Space* states) const {
  const int vy = shift.y() + y, vz = shift.z() + z;
  if (vy < 0 || vy >= grid_.n.y() || vz < 0 || vz >= grid_.n.z()) {
    std::fill(states, states + (x1 - x0), Space::Unknown);
    return;
  }
  const float* row = log_odds_.data() + grid_.index(0, vy, vz);
  for (int x = x0; x < x1; ++x) {
    const int vx = shift.x() + x;
    states[x - x0] = vx >= 0 && vx < grid_.n.x() ? stateOf(row[vx]) : Space::Unknown;
  }
}

OccupancyCounts OccupancyMap::count(const Eigen::AlignedBox3d& region) const {
  OccupancyCounts counts;
  const Grid g = gridOf(region);
  const Eigen::Vector3i shift = shiftOf(g);
  std::vector<Space> states(static_cast<std::size_t>(g.n.x()));
  for (int z = 0; z < g.n.z(); ++z)
    for (int y = 0; y < g.n.y(); ++y) {
      rowStates(shift, y, z, 0, g.n.x(), states.data());
      for (const Space s : states) counts.add(s);
    }
  return counts;
}

void OccupancyMap::writeOcTree(const std::filesystem::path& file) const {
  octomap::OcTree tree(edge_);
  for (int z = 0; z < grid_.n.z(); ++z)
    for (int y = 0; y < grid_.n.y(); ++y)
      for (int x = 0; x < grid_.n.x(); ++x) {
        const float l = log_odds_[grid_.index(x, y, z)];
        if (std::isnan(l)) continue;
        const Eigen::Vector3d c = grid_.centre(x, y, z);
        tree.setNodeValue(
            octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())), l, true);
      }
  tree.updateInnerOccupancy();
  if (!tree.writeBinary(file.string())) throw geometry::InputError(file.string() + ": cannot write the occupancy map");
}

UnknownSpace OccupancyMap::unknownSpace(const Eigen::AlignedBox3d& region, const std::vector<VoxelRule>& rules) const {
  UnknownSpace out;
  out.left_out.assign(rules.size(), 0);
  const Grid g = gridOf(region);
  const Eigen::Vector3i shift = shiftOf(g);
  std::vector<char> cells(static_cast<std::size_t>(g.n.prod()), 0);
  constexpr int kBlock = 8;  // voxels along each side of a block the rules are asked of
  std::vector<Holds> holds(rules.size());
  Space states[kBlock];
  for (int bz = 0; bz < g.n.z(); bz += kBlock)
    for (int by = 0; by < g.n.y(); by += kBlock)
      for (int bx = 0; bx < g.n.x(); bx += kBlock) {
        const Eigen::Vector3i lo(bx, by, bz);
        const Eigen::Vector3i hi = (lo.array() + kBlock).min(g.n.array());
        const Eigen::AlignedBox3d centres(g.centre(lo.x(), lo.y(), lo.z()),
                                          g.centre(hi.x() - 1, hi.y() - 1, hi.z() - 1));
        for (std::size_t k = 0; k < rules.size(); ++k)
          holds[k] = rules[k].block ? rules[k].block(centres) : Holds::Some;
        // The first rule that may hold for the block's voxels: when it holds for all of them (or
        // there is none), no voxel need be asked.
        std::size_t first = 0;
        while (first < rules.size() && holds[first] == Holds::None) ++first;
        const bool ask_each = first < rules.size() && holds[first] == Holds::Some;
        for (int z = lo.z(); z < hi.z(); ++z)
          for (int y = lo.y(); y < hi.y(); ++y) {
            rowStates(shift, y, z, lo.x(), hi.x(), states);
            for (int x = lo.x(); x < hi.x(); ++x) {
              const Space s = states[x - lo.x()];
              out.counts.add(s);
              if (s != Space::Unknown) continue;
              std::size_t k = first;  // then the first rule that holds for the voxel
              if (ask_each)
                for (; k < rules.size(); ++k)
                  if (holds[k] == Holds::All || (holds[k] == Holds::Some && rules[k].voxel(g.centre(x, y, z)))) break;
              if (k < rules.size())
                ++out.left_out[k];
              else
                cells[g.index(x, y, z)] = 1;
            }
          }
      }
  out.boxes = mergeIntoBoxes(g, cells);
  return out;
}

std::vector<Eigen::AlignedBox3d> OccupancyMap::mergeIntoBoxes(const Grid& g, std::vector<char>& cells) {
  std::vector<Eigen::AlignedBox3d> boxes;
  const auto set = [&](int x, int y, int z) { return cells[g.index(x, y, z)] != 0; };
  for (int z = 0; z < g.n.z(); ++z)
    for (int y = 0; y < g.n.y(); ++y)
      for (int x = 0; x < g.n.x(); ++x) {
        if (!set(x, y, z)) continue;
        int x1 = x + 1;
        while (x1 < g.n.x() && set(x1, y, z)) ++x1;
        const auto rowSet = [&](int yy, int zz) {
          for (int k = x; k < x1; ++k)
            if (!set(k, yy, zz)) return false;
          return true;
        };
        int y1 = y + 1;
        while (y1 < g.n.y() && rowSet(y1, z)) ++y1;
        const auto layerSet = [&](int zz) {
          for (int yy = y; yy < y1; ++yy)
            if (!rowSet(yy, zz)) return false;
          return true;
        };
        int z1 = z + 1;
        while (z1 < g.n.z() && layerSet(z1)) ++z1;
        for (int zz = z; zz < z1; ++zz)
          for (int yy = y; yy < y1; ++yy)
            for (int k = x; k < x1; ++k) cells[g.index(k, yy, zz)] = 0;
        boxes.emplace_back(g.origin + g.edge * Eigen::Vector3d(x, y, z),
                           g.origin + g.edge * Eigen::Vector3d(x1, y1, z1));
      }
  return boxes;
}

}  // namespace cellplan::perception
