#pragma once
// The run's report: pictures (PNG) of the reconstructed cell from above and from the front with
// the support surfaces and the object's path, key frames of the robot, and report.html tying
// them to each stage's figures.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "geometry/robot_model.h"
#include "geometry/scene.h"
#include "planning/plan.h"

namespace cellplan::app {

struct ReportInput {
  const geometry::Scene* scene = nullptr;
  const geometry::RobotModel* robot = nullptr;
  const planning::Plan* plan = nullptr;
  std::vector<Eigen::Vector3d> object_path;  // the object's position along the plan
  geometry::Pose initial, target;
  std::vector<std::pair<std::string, std::string>> figures;  // (stage, what it did)
  std::string graph_file;                                    // .svg or .dot beside the report
};

// Writes top.png, front.png, keyframes.png and report.html into dir.
void writeReport(const std::filesystem::path& dir, const ReportInput& input);

// Where the object is at every waypoint of the plan (planning::ObjectCarry): resting until a hand closes on it, then
// carried by that hand (T_tcp_object fixed at the grasp), handed over when the holder lets go
// while the other hand has closed on it.
std::vector<Eigen::Vector3d> objectPath(const geometry::RobotModel& robot, const planning::Plan& plan,
                                        const geometry::Pose& initial, geometry::Pose* final_pose = nullptr);

}  // namespace cellplan::app
