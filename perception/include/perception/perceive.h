#pragma once
// The perception stage end to end: a dataset to the reconstructed cell (scene.json).
#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geometry/scene.h"
#include "perception/dataset.h"
#include "perception/objects.h"
#include "perception/obstacles.h"
#include "perception/occupancy.h"
#include "perception/robot_filter.h"
#include "perception/support_surfaces.h"

namespace cellplan::perception {

struct PerceptionOptions {
  float voxel = 0.005f;  // fusion grid edge
  // Every pixel_step-th pixel of a depth frame is used. 2 is a quarter of the work, but measured
  // on the default recordings and mOSD it loses 2-8 % of the surfaces' area and box floors'
  // edges (normals over fewer, noisier points), so every pixel is used by default.
  int pixel_step = 1;
  std::optional<Eigen::Vector3d> up;        // absent: WAIST z when posed, else inferred
  std::optional<Eigen::AlignedBox3f> crop;  // in the output frame
  bool remove_outliers = true;
  // The occupancy map's voxel edge (perception/occupancy.h says why 2 cm).
  double occupancy_resolution = 0.02;
  // The space no view observed, within the robot's workspace (the crop: a posed dataset's default
  // one, or the one given; a lone cloud with neither has no workspace, and its unknown space is
  // only counted), is an obstacle of kind "unknown" unless this is false (`--unknown free`).
  bool unknown_as_obstacle = true;
  // The robot's own links removed from each frame (posed datasets); off without a robot.
  RobotFilterOptions robot_filter;
  SupportSurfaceOptions surfaces;
  ObstacleOptions obstacles;
  ObjectCandidateOptions objects;
};

struct PerceptionStats {
  std::size_t frames = 0;
  std::size_t points_in = 0;      // valid readings over all frames
  std::size_t points_robot = 0;   // of those, removed as the robot's (robot_filter.h)
  std::size_t points_fused = 0;   // after the voxel filter
  std::size_t points_kept = 0;    // after outlier removal and the crop
  OccupancyCounts occupancy;      // voxels of the workspace by state
  std::size_t unknown_boxes = 0;  // cells of the unknown obstacle
  double seconds_read = 0, seconds_occupancy = 0, seconds_fuse = 0, seconds_surfaces = 0, seconds_obstacles = 0;
  double seconds_robot_filter = 0;  // of seconds_read
};

struct PerceivedCell {
  geometry::Scene scene;  // frame "WAIST" when posed, "camera" otherwise
  PointCloud cloud;       // the filtered cloud segmentation ran on
  std::vector<FoundSurface> surfaces;
  PerceptionStats stats;
  std::shared_ptr<const OccupancyMap> occupancy;  // the fused map (always, from perceive()), written as occupancy.bt
  std::vector<std::string> notes;                 // what the user should know ("up inferred from ...")
};

using Progress = std::function<void(const std::string& stage, std::size_t done, std::size_t total)>;

PerceivedCell perceive(const Dataset& dataset, const PerceptionOptions& options = {}, const Progress& progress = {});

// Writes scene.json, the obstacle meshes (meshes/*.obj), the objects' (objects/*.obj, each in its frame),
// environment.obj and cloud.ply into `dir`, all or nothing: they are written to a sibling temporary folder that is
// renamed into place.
void writePerceivedCell(const PerceivedCell& cell, const std::filesystem::path& dir);

// Loads perceiving's module (perception/module/perception_module.h) now rather than on the first
// perceive(): a supervisor that forks its jobs (`cellplan batch`) loads it once for all of them.
// Throws std::runtime_error as perceive() would when the module cannot be loaded.
void loadPerception();

}  // namespace cellplan::perception
