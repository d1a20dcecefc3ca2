#include "recorder/recording.h"

#include <cstdio>
#include <ostream>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/mesh_io.h"
#include "geometry/robot_loader.h"
#include "geometry/scene.h"
#include "perception/joint_states.h"
#include "recorder/dataset_writer.h"
#include "recorder/ray_caster.h"
#include "recorder/shading.h"

namespace cellplan::recorder {
namespace {

// Colours a person can tell apart: wood for supports, blue-grey walls, the objects in red.
const Rgb kFloorColour{150, 150, 150};

Rgb obstacleColour(const std::string& kind) {
  if (kind == "support_slab") return {196, 160, 110};
  if (kind == "wall_slab") return {110, 130, 165};
  return {150, 150, 150};
}
constexpr Rgb kObjectColour{215, 70, 40};
constexpr Rgb kRobotColour{225, 225, 215};  // the HiroNX's white covers

struct Cell {
  std::vector<Surface> surfaces;
  std::vector<Rgb> colours;
  std::shared_ptr<const geometry::RobotModel> robot;  // when it is rendered
  Eigen::VectorXd robot_configuration;
};

// The robot's links at its named pose, in the robot's colour.
void addRobot(const RobotInCell& in_cell, Cell& cell) {
  cell.robot = geometry::loadRobot(in_cell.description);
  cell.robot_configuration = cell.robot->namedPose(in_cell.pose);
  for (Surface& link : robotSurfaces(*cell.robot, cell.robot_configuration)) {
    cell.surfaces.push_back(std::move(link));
    cell.colours.push_back(kRobotColour);
  }
}

Cell cellOf(const RecordingRequest& request) {
  const geometry::Scene scene = geometry::readScene(request.scene);
  Cell cell;
  for (const auto& o : scene.obstacles) {
    cell.surfaces.push_back({o.id, *o.mesh});  // obstacle meshes are in the scene's frame already
    cell.colours.push_back(obstacleColour(o.kind));
  }
  for (const ObjectPlacement& object : request.objects) {
    const geometry::TriangleMesh mesh = geometry::loadMesh(object.mesh);
    cell.surfaces.push_back({object.mesh.filename().string(), transformed(mesh, object.T_world_object())});
    cell.colours.push_back(kObjectColour);
  }
  if (request.robot) addRobot(*request.robot, cell);
  if (request.floor) {
    geometry::TriangleMesh floor;
    geometry::appendBox(floor, Eigen::AlignedBox3d(Eigen::Vector3d(-3, -3, *request.floor - 0.05),
                                                   Eigen::Vector3d(3, 3, *request.floor)));
    cell.surfaces.push_back({"floor", floor});
    cell.colours.push_back(kFloorColour);
  }
  return cell;
}

std::size_t readings(const DepthImage& depth) {
  std::size_t n = 0;
  for (double z : depth.pixels) n += z > 0.0 ? 1 : 0;
  return n;
}

}  // namespace

void record(const RecordingRequest& request, std::ostream& progress) {
  if (!(request.frame_rate > 0.0)) throw geometry::InputError("the frame rate must be positive");
  const Cell cell = cellOf(request);
  const std::vector<geometry::Pose> poses = sweepArc(request.sweep);
  DatasetWriter writer(request.output, request.sensor);
  writeGroundTruth(writer.folder() / "ground_truth", request.scene, request.objects);
  const RayCaster caster(cell.surfaces);
  std::vector<double> timestamps;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const TrueView view = caster.render(request.sensor.intrinsics, poses[i]);
    RecordedFrame frame{request.first_timestamp + static_cast<double>(i) / request.frame_rate, poses[i],
                        measureDepth(request.sensor, view, request.seed, i), shade(view, cell.colours)};
    writer.addFrame(frame);
    timestamps.push_back(frame.timestamp);
    const std::size_t n = readings(frame.depth);
    char line[160];
    std::snprintf(line, sizeof line, "frame %zu/%zu at %.6f s: %zu depth readings (%.1f%% of the image)\n", i + 1,
                  poses.size(), frame.timestamp, n, 100.0 * static_cast<double>(n) / frame.depth.pixels.size());
    progress << line << std::flush;
  }
  if (cell.robot) {
    geometry::writeFileAtomically(
        writer.folder() / "joint_states.txt",
        perception::jointStatesText(*cell.robot, timestamps,
                                    std::vector<Eigen::VectorXd>(timestamps.size(), cell.robot_configuration),
                                    "joint angles of " + cell.robot->name() + ", held at its named pose '" +
                                        request.robot->pose + "' (cellplan-record)"));
  }
  writer.commit();
  progress << "dataset written: " << request.output.string() << "\n";
}

}  // namespace cellplan::recorder
