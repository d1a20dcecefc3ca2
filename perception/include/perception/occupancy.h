#pragma once
// Space in three states: the frames fused into an occupancy map (OctoMap) by casting each frame's
// rays from its camera. A voxel a ray passed through is free, one a ray ended in is occupied, one
// no ray reached is unknown: no claim is made about it, so planning treats it as an obstacle.
#include <Eigen/Geometry>
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "perception/point_cloud.h"

namespace cellplan::perception {

enum class Space { Unknown, Free, Occupied };

struct OccupancyCounts {
  std::size_t free = 0, occupied = 0, unknown = 0;  // voxels of a region
};

class OccupancyMap {
 public:
  // `resolution`: the voxel edge. 2 cm fuses a 640x480 frame in about 30 ms on one core (1 cm
  // takes eight times as long), and 2 cm is the margin a collision model of unseen space needs.
  explicit OccupancyMap(double resolution = 0.02);
  ~OccupancyMap();
  OccupancyMap(OccupancyMap&&) noexcept;
  OccupancyMap& operator=(OccupancyMap&&) noexcept;

  // One frame, its points in the map's frame, seen from `origin` (the camera's centre there).
  // The ray to every reading of `frame` frees the voxels it crossed; the voxels the readings of
  // `occupying` (a subset: the frame less the robot's own links) ended in are occupied. A reading
  // on the robot frees the space up to it: the camera saw through it to the robot, which is no
  // obstacle of the cell's. Missing readings (NaN) say nothing: a Kinect gives none both for a
  // surface too far and for one it cannot see, so no space is freed.
  // With `bounds`, a ray is followed only up to where it leaves them: the map answers for the
  // workspace, and a room's floor 2 m off would cost most of a frame's time.
  void insertFrame(const PointCloud& frame, const PointCloud& occupying, const Eigen::Vector3d& origin,
                   const std::optional<Eigen::AlignedBox3d>& bounds = std::nullopt);

  double resolution() const;

  // The voxels of `region` in each state.
  OccupancyCounts count(const Eigen::AlignedBox3d& region) const;

  // The unknown voxels of `region` merged into disjoint axis-aligned boxes (greedily: runs along
  // x, then rows of equal runs along y, then stacks of equal rows along z), leaving out the
  // voxels whose centre `excluded` returns true for. A box covers whole voxels.
  template <class Excluded>
  std::vector<Eigen::AlignedBox3d> unknownBoxes(const Eigen::AlignedBox3d& region, Excluded excluded) const {
    const std::vector<Space> state = states(region);
    const Grid g = gridOf(region);
    std::vector<char> grid(state.size(), 0);
    for (int z = 0; z < g.n.z(); ++z)
      for (int y = 0; y < g.n.y(); ++y)
        for (int x = 0; x < g.n.x(); ++x) {
          const std::size_t i = g.index(x, y, z);
          grid[i] = state[i] == Space::Unknown && !excluded(g.centre(x, y, z));
        }
    return mergeIntoBoxes(g, grid);
  }

 private:
  struct Grid {
    Eigen::Vector3d origin;  // the corner of voxel (0, 0, 0)
    double edge;
    Eigen::Vector3i n;
    std::size_t index(int x, int y, int z) const { return (static_cast<std::size_t>(z) * n.y() + y) * n.x() + x; }
    Eigen::Vector3d centre(int x, int y, int z) const { return origin + edge * (Eigen::Vector3d(x, y, z).array() + 0.5).matrix(); }
  };
  Grid gridOf(const Eigen::AlignedBox3d& region) const;
  std::vector<Space> states(const Eigen::AlignedBox3d& region) const;  // by Grid::index
  static std::vector<Eigen::AlignedBox3d> mergeIntoBoxes(const Grid& grid, std::vector<char>& cells);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellplan::perception
