#include "perceive_command.h"

#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "configuration_input.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/robot_loader.h"
#include "perception/perceive.h"

namespace cellplan::app {
namespace {

struct PerceiveInput {
  std::string input;
  std::string out;
  std::string camera;
  std::string intrinsics;
  std::string depth_topic;
  std::string info_topic;
  std::string up = "auto";
  std::string crop;
  float voxel = 0.005f;
  std::string unknown = "obstacle";
  std::string robot = defaultRobotPath();  // removed from the frames (perception's robot filter)
  double robot_padding = perception::RobotFilterOptions{}.padding;
  bool no_robot_filter = false;
  bool force = false;  // replace a non-empty output folder
};

int perceive(const PerceiveInput& in) {
  // Before any work: a perception takes seconds, and its output must not land on what the user keeps.
  geometry::checkOutputFolder(in.out, in.force, "-o");
  perception::DatasetOptions dataset_options;
  if (!in.camera.empty()) dataset_options.camera_file = in.camera;
  if (!in.intrinsics.empty()) dataset_options.intrinsics = perception::parseIntrinsics(in.intrinsics, "--intrinsics");
  dataset_options.depth_topic = in.depth_topic;
  dataset_options.info_topic = in.info_topic;
  const perception::Dataset dataset = perception::openDataset(in.input, dataset_options);

  perception::PerceptionOptions options;
  options.voxel = in.voxel;
  options.unknown_as_obstacle = in.unknown == "obstacle";
  if (!in.no_robot_filter) options.robot_filter = {geometry::loadRobot(in.robot), in.robot_padding};
  if (in.up != "auto") {
    const auto v = perception::parseNumbers(in.up, "--up", 3);
    const Eigen::Vector3d up(v[0], v[1], v[2]);
    if (up.norm() < 1e-9) throw geometry::InputError("--up: a zero vector has no direction");
    options.up = up.normalized();
  }
  if (!in.crop.empty()) {
    const auto v = perception::parseNumbers(in.crop, "--crop", 6);
    options.crop = Eigen::AlignedBox3f(Eigen::Vector3f(v[0], v[1], v[2]), Eigen::Vector3f(v[3], v[4], v[5]));
    if (options.crop->isEmpty()) throw geometry::InputError("--crop: the minimum corner must be below the maximum");
  }
  std::cerr << "perceive: " << dataset.source.string() << " (" << perception::toString(dataset.layout) << ", "
            << dataset.frames.size() << " frame" << (dataset.frames.size() == 1 ? "" : "s")
            << (dataset.posed() ? ", camera poses in WAIST" : ", no camera pose") << ")\n";
  for (const std::string& note : dataset.notes) std::cout << "note: " << note << "\n";
  std::string last_stage;
  const auto progress = [&](const std::string& stage, std::size_t done, std::size_t total) {
    if (stage != last_stage && !last_stage.empty()) std::cerr << "\n";
    last_stage = stage;
    std::cerr << "\r  " << stage << " " << done << "/" << total << std::flush;
  };
  const perception::PerceivedCell cell = perception::perceive(dataset, options, progress);
  std::cerr << "\n";
  perception::writePerceivedCell(cell, in.out);

  const auto& s = cell.stats;
  std::cout << std::fixed << std::setprecision(3);
  for (const std::string& note : cell.notes) std::cout << "note: " << note << "\n";
  std::cout << "points: " << s.points_in << " read, " << s.points_robot << " on the robot removed, " << s.points_fused
            << " fused at " << options.voxel * 1000 << " mm, " << s.points_kept << " kept\n";
  std::cout << "support surfaces (" << cell.surfaces.size() << "):\n";
  for (const auto& f : cell.surfaces)
    std::cout << "  " << std::left << std::setw(12) << f.surface.id << std::right << " height " << f.surface.height
              << " m, area " << f.surface.area_m2 << " m2, " << f.surface.polygon.size() << " corners, "
              << f.inliers.size() << " points, rms " << f.rms * 1000 << " mm\n";
  std::map<std::string, int> kinds;
  for (const auto& o : cell.scene.obstacles) ++kinds[o.kind];
  std::cout << "obstacles (" << cell.scene.obstacles.size() << "):";
  for (const auto& [kind, count] : kinds) std::cout << " " << count << " " << kind;
  std::cout << "\noccupancy: " << s.occupancy.free << " free, " << s.occupancy.occupied << " occupied, "
            << s.occupancy.unknown << " unknown voxels of " << cell.occupancy->resolution() * 1000
            << " mm in the workspace"
            << (options.unknown_as_obstacle
                    ? ", the unknown as " + std::to_string(s.unknown_boxes) + " boxes of one obstacle"
                    : ", the unknown taken as free (--unknown free)");
  std::cout << "\ntime: read " << s.seconds_read << " s (robot filter " << s.seconds_robot_filter << " s), occupancy "
            << s.seconds_occupancy << " s, fuse " << s.seconds_fuse << " s, surfaces " << s.seconds_surfaces
            << " s, obstacles " << s.seconds_obstacles << " s\n";
  std::cout << "written to " << (std::filesystem::path(in.out) / "scene.json").string() << "\n";
  return cell.surfaces.empty() ? 1 : 0;
}

}  // namespace

void addPerceiveCommand(CLI::App& app, int& exit_code) {
  auto in = std::make_shared<PerceiveInput>();
  CLI::App* cmd = app.add_subcommand(
      "perceive", "Reconstruct the cell from a depth dataset: support surfaces and obstacle polyhedra (scene.json)");
  cmd->add_option("input", in->input,
                  "a TUM RGB-D folder, a PCD file or folder of them, a 16-bit depth PNG, or a ROS bag")
      ->required();
  cmd->add_option("-o,--out", in->out,
                  "output folder (scene.json, meshes/, environment.obj, cloud.ply); a non-empty one only with --force")
      ->required();
  cmd->add_option("--camera", in->camera, "camera.yaml (intrinsics, depth scale, camera pose in WAIST)");
  cmd->add_option("--intrinsics", in->intrinsics, "fx,fy,cx,cy[,depth_scale] for a lone depth PNG");
  addBagTopicOptions(*cmd, in->depth_topic, in->info_topic);
  cmd->add_option("--up", in->up, "auto, or X,Y,Z: the up direction in the data's frame")->capture_default_str();
  cmd->add_option("--crop", in->crop,
                  "xmin,ymin,zmin,xmax,ymax,zmax in the output frame (default: the robot's workspace when posed)");
  // Below 1 mm the grid of a cell has billions of cells; above 10 cm no table edge is left.
  cmd->add_option("--voxel", in->voxel, "fusion voxel edge, metres")
      ->capture_default_str()
      ->check(finiteNumberIn(0.001, 0.1));
  addUnknownOption(*cmd, in->unknown);
  cmd->add_option("--robot", in->robot, "robot description: its links are removed from the frames of a posed dataset")
      ->capture_default_str();
  // 20 cm: more than a HiroNX link's radius, where the filter would eat the cell around the arms.
  cmd->add_option("--robot-padding", in->robot_padding, "metres beyond the robot's collision shapes removed with them")
      ->capture_default_str()
      ->check(finiteNumberIn(0, 0.2));
  cmd->add_flag("--no-robot-filter", in->no_robot_filter,
                "keep the robot's own links in the data (they become obstacles)");
  cmd->add_flag("--force", in->force, "replace a non-empty output folder (as a whole, once the new one is complete)");
  cmd->callback([in, &exit_code] { exit_code = perceive(*in); });
}

}  // namespace cellplan::app
