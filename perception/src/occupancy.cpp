#include "perception/occupancy.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>

namespace cellplan::perception {

struct OccupancyMap::Impl {
  explicit Impl(double resolution) : tree(resolution) {}
  octomap::OcTree tree;
};

OccupancyMap::OccupancyMap(double resolution) : impl_(std::make_unique<Impl>(resolution)) {}
OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

double OccupancyMap::resolution() const { return impl_->tree.getResolution(); }

namespace {

// Where the ray from `from` (inside `box`) to `to` leaves the box, or `to` when it does not.
Eigen::Vector3d clipped(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const Eigen::AlignedBox3d& box) {
  if (box.contains(to)) return to;
  const Eigen::Vector3d d = to - from;
  double t = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 0) t = std::min(t, (box.max()[k] - from[k]) / d[k]);
    if (d[k] < 0) t = std::min(t, (box.min()[k] - from[k]) / d[k]);
  }
  return from + std::max(t, 0.0) * d;
}

}  // namespace

void OccupancyMap::insertFrame(const PointCloud& frame, const PointCloud& occupying, const Eigen::Vector3d& origin,
                               const std::optional<Eigen::AlignedBox3d>& bounds) {
  octomap::OcTree& tree = impl_->tree;
  const octomap::point3d from(static_cast<float>(origin.x()), static_cast<float>(origin.y()), static_cast<float>(origin.z()));
  // Many pixels end in one voxel: cast one ray per voxel a reading ended in (OctoMap's
  // "discretized" insertion), to its centre.
  octomap::KeySet ends, ends_free_only, free_cells;
  for (const Eigen::Vector3f& p : occupying.points) {
    octomap::OcTreeKey key;
    if (p.allFinite() && tree.coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), key)) ends.insert(key);
  }
  const bool clip = bounds && bounds->contains(origin);
  for (const Eigen::Vector3f& p : frame.points) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d end = clip ? clipped(origin, p.cast<double>(), *bounds) : Eigen::Vector3d(p.cast<double>());
    octomap::OcTreeKey key;
    if (tree.coordToKeyChecked(octomap::point3d(end.x(), end.y(), end.z()), key)) ends_free_only.insert(key);
  }
  octomap::KeyRay ray;
  const auto castTo = [&](const octomap::OcTreeKey& key) {
    if (!tree.computeRayKeys(from, tree.keyToCoord(key), ray)) return;
    free_cells.insert(ray.begin(), ray.end());
  };
  for (const octomap::OcTreeKey& key : ends) castTo(key);
  for (const octomap::OcTreeKey& key : ends_free_only)
    if (!ends.count(key)) castTo(key);
  // A voxel some reading ended in is occupied even where another ray passed through it (the
  // ray grazed the surface's voxel): OctoMap's own rule for one scan.
  for (const octomap::OcTreeKey& key : free_cells)
    if (!ends.count(key)) tree.updateNode(key, false, true);
  for (const octomap::OcTreeKey& key : ends) tree.updateNode(key, true, true);
  tree.updateInnerOccupancy();
}

OccupancyMap::Grid OccupancyMap::gridOf(const Eigen::AlignedBox3d& region) const {
  // Aligned with the tree's voxels, whose faces lie at whole multiples of the resolution.
  const double edge = resolution();
  Grid g;
  g.edge = edge;
  const Eigen::Vector3d lo = (region.min() / edge).array().floor().matrix() * edge;
  const Eigen::Vector3d hi = (region.max() / edge).array().ceil().matrix() * edge;
  g.origin = lo;
  g.n = ((hi - lo) / edge).array().round().cast<int>().max(0).matrix();
  return g;
}

std::vector<Space> OccupancyMap::states(const Eigen::AlignedBox3d& region) const {
  const Grid g = gridOf(region);
  std::vector<Space> state(static_cast<std::size_t>(g.n.prod()), Space::Unknown);
  if (state.empty()) return state;
  const octomap::OcTree& tree = impl_->tree;
  const Eigen::Vector3d top = g.origin + g.edge * g.n.cast<double>();
  const octomap::point3d lo(g.origin.x(), g.origin.y(), g.origin.z()), hi(top.x(), top.y(), top.z());
  for (auto it = tree.begin_leafs_bbx(lo, hi), end = tree.end_leafs_bbx(); it != end; ++it) {
    // A leaf is a voxel or, where the tree was pruned, a cube of 2^k of them.
    const double half = it.getSize() / 2;
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    const Eigen::Vector3i first = (((c.array() - half - g.origin.array()) / g.edge).round().cast<int>()).max(0).matrix();
    const Eigen::Vector3i last = (((c.array() + half - g.origin.array()) / g.edge).round().cast<int>()).min(g.n.array()).matrix();
    const Space s = tree.isNodeOccupied(*it) ? Space::Occupied : Space::Free;
    for (int z = first.z(); z < last.z(); ++z)
      for (int y = first.y(); y < last.y(); ++y)
        for (int x = first.x(); x < last.x(); ++x) state[g.index(x, y, z)] = s;
  }
  return state;
}

OccupancyCounts OccupancyMap::count(const Eigen::AlignedBox3d& region) const {
  OccupancyCounts counts;
  for (const Space s : states(region)) {
    if (s == Space::Unknown) ++counts.unknown;
    else if (s == Space::Free) ++counts.free;
    else ++counts.occupied;
  }
  return counts;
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
        boxes.emplace_back(g.origin + g.edge * Eigen::Vector3d(x, y, z), g.origin + g.edge * Eigen::Vector3d(x1, y1, z1));
      }
  return boxes;
}

}  // namespace cellplan::perception
