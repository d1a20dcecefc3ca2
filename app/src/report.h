#pragma once
// The run's report: report.html, one file that opens offline (its pictures, data and script are
// inside it): the cell in 3D (the operator console's view, console/web/src/report.js) with the
// plan's timeline; every joint's position and velocity against its limits (joint_plots.h); still
// pictures for print, shaded and in perspective (shaded_view.h): the cell from above and from the
// front, the robot at the end of each step; the figures of each stage. The pictures are also
// written beside it (top.png, front.png, keyframes.png, joints.png).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "execution/time_parameterization.h"
#include "geometry/robot_model.h"
#include "geometry/scene.h"
#include "perception/point_cloud.h"
#include "planning/object_model.h"
#include "planning/plan.h"

namespace cellplan::app {

struct ReportInput {
  const geometry::Scene* scene = nullptr;
  const geometry::RobotModel* robot = nullptr;
  const planning::Plan* plan = nullptr;
  const planning::ObjectModel* object = nullptr;
  std::vector<Eigen::Vector3d> object_path;  // the object's position along the plan
  geometry::Pose initial, target;
  std::vector<std::pair<std::string, std::string>> figures;  // (stage, what it did)
  std::string graph_file;                                    // .svg or .dot beside the report
  execution::TimingLimits limits;                            // what the plan was timed to (execution::timingLimits)
  const perception::PointCloud* cloud = nullptr;             // the fused cloud, drawn in the 3D view; none: not drawn
  // The page's script (web/report.js beside the cellplan program, bundled by console/CMakeLists.txt).
  // When it is missing the page says so in place of the 3D view; everything else is there.
  std::filesystem::path page_script;
  std::vector<std::pair<std::string, std::string>> assumptions;  // (what, what was taken for it): assumed, not measured
  std::string moved_object;  // the perceived object moved (drawn as the object, not among the others)
};

// Writes report.html, top.png, front.png, keyframes.png and joints.png into dir. Throws
// InputError when a file cannot be written, std::invalid_argument for an input without a scene,
// robot, plan (with steps), object or timing limits.
void writeReport(const std::filesystem::path& dir, const ReportInput& input);

// A run that failed: why and where, what it had done and assumed, the perceived cell when it got
// that far (pictures of it, top.png and front.png beside), and for a planning failure the graph's
// holds per component.
struct FailureReportInput {
  std::string stage, reason;
  std::vector<std::pair<std::string, std::string>> figures;
  const geometry::Scene* scene = nullptr;  // none: perception did not get that far
  const geometry::RobotModel* robot = nullptr;
  const planning::ObjectModel* object = nullptr;  // the object to move, at `initial`; none: not known
  geometry::Pose initial = geometry::Pose::Identity();
  std::string moved_object;
  std::vector<std::pair<std::string, int>> components;  // (component, holds)
  std::string graph_file;                               // beside the report
};
// Writes report.html (and with a scene top.png, front.png) into dir. Throws InputError when a
// file cannot be written.
void writeFailureReport(const std::filesystem::path& dir, const FailureReportInput& input);

// Where the object is at every waypoint of the plan (planning::ObjectCarry): resting until a hand closes on it, then
// carried by that hand (T_tcp_object fixed at the grasp), handed over when the holder lets go
// while the other hand has closed on it.
std::vector<Eigen::Vector3d> objectPath(const geometry::RobotModel& robot, const planning::Plan& plan,
                                        const geometry::Pose& initial, geometry::Pose* final_pose = nullptr);

}  // namespace cellplan::app
