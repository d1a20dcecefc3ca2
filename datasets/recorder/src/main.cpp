// cellplan-record: renders a described cell through a Kinect v1 model into a TUM RGB-D dataset.
// Exit codes: 0 done, 2 bad input (the message names the file or flag), 3 an internal error.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <iostream>
#include <numbers>

#include "geometry/errors.h"
#include "recorder/recording.h"
#include "recorder/recording_bag.h"

namespace {

using cellplan::geometry::InputError;

// "x,y,z" as exactly `count` finite numbers; the message names the flag and what it expects.
std::vector<double> numbers(const std::string& text, std::size_t count, const std::string& flag,
                            const std::string& expected) {
  std::vector<double> values;
  const char* p = text.data();
  const char* end = text.data() + text.size();
  while (p <= end) {
    const char* comma = std::find(p, end, ',');
    double value = 0.0;
    const auto [last, error] = std::from_chars(p, comma, value);
    if (error != std::errc() || last != comma || !std::isfinite(value)) {
      throw InputError(flag + ": expected " + expected + ", got '" + text + "'");
    }
    values.push_back(value);
    p = comma + 1;
  }
  if (values.size() != count) throw InputError(flag + ": expected " + expected + ", got '" + text + "'");
  return values;
}

Eigen::Vector3d point(const std::string& text, const std::string& flag) {
  const auto v = numbers(text, 3, flag, "x,y,z in metres");
  return {v[0], v[1], v[2]};
}

std::vector<cellplan::recorder::ObjectPlacement> placements(const std::vector<std::string>& meshes,
                                                            const std::vector<std::string>& poses) {
  if (meshes.size() != poses.size()) {
    throw InputError("each --object needs one --object-pose: got " + std::to_string(meshes.size()) + " object(s) and " +
                     std::to_string(poses.size()) + " pose(s)");
  }
  std::vector<cellplan::recorder::ObjectPlacement> objects;
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const auto v = numbers(poses[i], 6, "--object-pose", "x,y,z,roll,pitch,yaw in metres and radians");
    objects.push_back({meshes[i], {v[0], v[1], v[2]}, {v[3], v[4], v[5]}});
  }
  return objects;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "cellplan-record: renders a cell (the obstacles of a scene.json), objects and the robot through a "
      "Kinect v1 model along a hand-held sweep, into a TUM RGB-D dataset with camera.yaml, the ground truth and the "
      "robot's joint_states.txt; with --bag also as a ROS 1 bag (or, with --from, an existing recording as a bag)"};
  cellplan::recorder::RecordingRequest request;
  std::vector<std::string> object_meshes;
  std::vector<std::string> object_poses;
  std::string eye = "0.6,0,1.0";
  std::string look_at = "0.45,0,-0.2";
  double arc_deg = 30.0;
  std::string robot;
  std::string robot_pose = cellplan::recorder::RobotInCell{}.pose;
  std::string bag;
  std::string from;
  app.add_option("scene", request.scene, "scene.json of the cell (not with --from)");
  app.add_option("-o,--output", request.output, "Dataset folder to write (replaced as a whole; not with --from)");
  app.add_option("--bag", bag,
                 "Also write the recording as a ROS 1 bag (depth 16UC1 mm, camera_info, /tf_static and /tf to WAIST, "
                 "/joint_states; replaced as a whole)");
  std::string bag_depth = "mm";
  app.add_option("--bag-depth", bag_depth,
                 "The bag's depth: mm (16UC1, as a Kinect's driver records) or m (32FC1, as measured)")
      ->capture_default_str()
      ->check(CLI::IsMember({"mm", "m"}));
  app.add_option("--from", from, "Write the --bag of this recorded dataset folder instead of rendering one");
  app.add_option("--object", object_meshes, "Object mesh (metres) to place in the cell; repeatable");
  app.add_option("--object-pose", object_poses, "x,y,z,roll,pitch,yaw of the object in WAIST, one per --object");
  app.add_option("--robot", robot,
                 "Robot description (.robot.json or URDF) to render, its WAIST at the origin; its joint angles go to "
                 "joint_states.txt (without it: the cell alone)");
  app.add_option("--robot-pose", robot_pose, "Named pose of the --robot its links are rendered at")
      ->capture_default_str();
  app.add_option("--floor", request.floor,
                 "Height of the room's floor in WAIST (m), rendered under the cell; none: rays that miss the cell have "
                 "no reading");
  app.add_option("--frames", request.sweep.frames, "Frames along the sweep")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  app.add_option("--seed", request.seed, "Noise seed: the same seed gives the same images")->capture_default_str();
  app.add_option("--eye", eye,
                 "Camera position in WAIST at the middle of the sweep (x,y,z; --eye=-1,0,1 for a "
                 "leading minus)")
      ->capture_default_str();
  app.add_option("--look-at", look_at, "Point the camera looks at, in WAIST (x,y,z)")->capture_default_str();
  app.add_option("--arc-deg", arc_deg, "Degrees the camera sweeps about the vertical through the look-at point")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 180.0));
  try {
    app.parse(argc, argv);
    const auto depth =
        bag_depth == "m" ? cellplan::recorder::BagDepth::Metres : cellplan::recorder::BagDepth::Millimetres;
    if (!from.empty()) {
      if (bag.empty()) throw InputError("--from needs a --bag to write");
      if (!request.scene.empty() || !request.output.empty())
        throw InputError("--from takes no scene and no --output: it renders nothing");
      cellplan::recorder::writeRecordingBag(from, bag, depth);
      std::cerr << "wrote " << bag << " from " << from << "\n";
      return 0;
    }
    if (request.scene.empty() || request.output.empty())
      throw InputError("a scene and --output are needed (or --from and --bag)");
    request.sweep.eye = point(eye, "--eye");
    request.sweep.target = point(look_at, "--look-at");
    request.sweep.arc = arc_deg * std::numbers::pi / 180.0;
    request.objects = placements(object_meshes, object_poses);
    if (!robot.empty())
      request.robot = cellplan::recorder::RobotInCell{robot, robot_pose};
    else if (app.count("--robot-pose"))
      throw InputError("--robot-pose needs a --robot to pose");
    cellplan::recorder::record(request, std::cerr);
    if (!bag.empty()) {
      cellplan::recorder::writeRecordingBag(request.output, bag, depth);
      std::cerr << "wrote " << bag << "\n";
    }
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
