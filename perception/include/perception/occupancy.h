#pragma once
// Space in three states: the frames fused into an occupancy map by casting each frame's rays from
// its camera. A voxel a ray passed through is free, one a ray ended in is occupied, one no ray
// reached is unknown: no claim is made about it, so planning treats it as an obstacle.
//
// The map covers a fixed region (the robot's workspace) as a dense grid: a cell's workspace is a
// few million voxels at most, and a dense grid updates a frame's hundreds of thousands of free
// voxels in a few milliseconds where an octree (OctoMap) spends a hundred (measured: 114 ms against
// 9 ms for one 640x480 frame, bench_perception). Updates follow OctoMap's sensor model (its
// default hit and miss log-odds and clamping), and writeOcTree hands the map to OctoMap, the
// format MoveIt and RViz users load.
#include <Eigen/Geometry>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "perception/point_cloud.h"

namespace cellplan::perception {

enum class Space { Unknown, Free, Occupied };

struct OccupancyCounts {
  std::size_t free = 0, occupied = 0, unknown = 0;  // voxels of a region
  void add(Space s) {
    unknown += s == Space::Unknown;
    free += s == Space::Free;
    occupied += s == Space::Occupied;
  }
};

// What a rule says of a block of voxels, asked of the box their centres span: it holds for none
// of them, for all of them, or for some (and is then asked of each voxel's centre).
enum class Holds { None, All, Some };

// A rule that leaves voxels out of the unknown space (under a surface, on the robot, in no view's
// field). It is asked of blocks first: most blocks of a workspace lie wholly inside or outside
// what a rule describes, and the block's answer spares the test of each of its voxels.
struct VoxelRule {
  std::function<Holds(const Eigen::AlignedBox3d& centres)> block;  // unset: Some
  std::function<bool(const Eigen::Vector3d& centre)> voxel;
};

struct UnknownSpace {
  std::vector<Eigen::AlignedBox3d> boxes;  // the unknown voxels the rules left, merged
  std::vector<std::size_t> left_out;       // of each rule, the unknown voxels it left out (the first rule that holds)
  OccupancyCounts counts;                  // the region's voxels in each state (as count() gives them)
};

class OccupancyMap {
 public:
  // The voxels of edge `resolution` that meet `region`, aligned with OctoMap's (faces at whole
  // multiples of the resolution). 2 cm is the margin a collision model of unseen space needs;
  // 1 cm costs eight times the memory and time.
  OccupancyMap(const Eigen::AlignedBox3d& region, double resolution = 0.02);

  // One frame, its points in the map's frame, seen from `origin` (the camera's centre there).
  // The ray to every reading of `frame` frees the voxels it crossed; the voxels the readings of
  // `occupying` (a subset: the frame less the robot's own links) ended in are occupied. A reading
  // on the robot frees the space up to it: the camera saw through it to the robot, which is no
  // obstacle of the cell's. Missing readings (NaN) say nothing: a Kinect gives none both for a
  // surface too far and for one it cannot see, so no space is freed. Rays are followed only
  // inside the map's region; a reading beyond it frees the whole crossing.
  void insertFrame(const PointCloud& frame, const PointCloud& occupying, const Eigen::Vector3d& origin);

  double resolution() const { return edge_; }
  const Eigen::AlignedBox3d& region() const { return region_; }

  Space at(const Eigen::Vector3d& p) const;  // outside the region: Unknown

  // The voxels of `region` in each state (those outside the map's region are unknown).
  OccupancyCounts count(const Eigen::AlignedBox3d& region) const;

  // The unknown voxels of `region` merged into disjoint axis-aligned boxes (greedily: runs along
  // x, then rows of equal runs along y, then stacks of equal rows along z), leaving out the
  // voxels a rule holds for (VoxelRule). A box covers whole voxels.
  UnknownSpace unknownSpace(const Eigen::AlignedBox3d& region, const std::vector<VoxelRule>& rules = {}) const;

  // The map as an OctoMap octree file (.bt: free and occupied voxels, the unknown left out).
  void writeOcTree(const std::filesystem::path& file) const;

 private:
  struct Grid {
    Eigen::Vector3d origin;  // the corner of voxel (0, 0, 0)
    double edge;
    Eigen::Vector3i n;
    std::size_t index(int x, int y, int z) const { return (static_cast<std::size_t>(z) * n.y() + y) * n.x() + x; }
    Eigen::Vector3d centre(int x, int y, int z) const {
      return origin + edge * (Eigen::Vector3d(x, y, z).array() + 0.5).matrix();
    }
  };
  Grid gridOf(const Eigen::AlignedBox3d& region) const;
  // The states of voxels x0 .. x1 - 1 of row (y, z) of a grid on the map's lattice `shift` voxels
  // from it, into states[0 ..]: the row's bounds checked once, not per voxel.
  void rowStates(const Eigen::Vector3i& shift, int y, int z, int x0, int x1, Space* states) const;
  Eigen::Vector3i shiftOf(const Grid& g) const {  // g's voxel (0, 0, 0) in grid_
    return ((g.origin - grid_.origin) / edge_).array().round().cast<int>();
  }
  static Space stateOf(float log_odds) {
    return log_odds != log_odds ? Space::Unknown : log_odds > 0 ? Space::Occupied : Space::Free;
  }
  static std::vector<Eigen::AlignedBox3d> mergeIntoBoxes(const Grid& grid, std::vector<char>& cells);
  // Marks the voxels the segment a -> b crosses (clipped to the grid) kPassed in scratch_; the
  // voxel b lies in is left out when `to_end` (the reading's own voxel).
  void castRay(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool to_end);
  // p's index in grid_, or kOutside (a plain index, not an optional: this runs for every reading).
  static constexpr std::size_t kOutside = ~std::size_t{0};
  std::size_t voxelOf(const Eigen::Vector3d& p) const;

  double edge_;
  Eigen::AlignedBox3d region_;
  Grid grid_;
  std::vector<float> log_odds_;         // NaN: unknown
  std::vector<unsigned char> scratch_;  // one frame's marks (kPassed, kHit, kCast), cleared after it
};

}  // namespace cellplan::perception
