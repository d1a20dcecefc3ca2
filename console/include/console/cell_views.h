#pragma once
// What the page draws, as JSON (and the cloud as bytes): the perceived cell, the robot's shapes
// and link poses, the plan's timeline. Poses go out as 7 numbers [x y z qx qy qz qw]. The
// operator console serves these; the run's report (app/src/report.h) carries the same in its page.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "execution/timed_plan.h"
#include "geometry/robot_model.h"
#include "geometry/scene.h"
#include "perception/point_cloud.h"
#include "planning/object_model.h"
#include "planning/plan.h"

namespace cellplan::console {

// Support surfaces (polygons), obstacles (meshes), the object (mesh, initial pose) and which
// faces it can stand on.
nlohmann::json sceneView(const geometry::Scene& scene, const planning::ObjectModel& object,
                         const geometry::Pose& initial);

// The cloud for display: one point per cell of a grid coarse enough for at most max_points
// points (the planner works on the full cloud; the page only has to stay interactive).
// Little-endian float32 x y z per point.
std::string displayCloud(const perception::PointCloud& cloud, std::size_t max_points);

// The links that have collision shapes, each with its shapes in the link frame; their poses at
// rest (the robot's default configuration, `rest`); the configuration's joint names in order
// (`joints`, the order of the execution's live joint angles).
nlohmann::json robotView(const geometry::RobotModel& robot);
// Their poses at q, in robotView's order, flattened.
std::vector<double> linkPoses(const geometry::RobotModel& robot, const Eigen::VectorXd& q);

// The plan's timeline: `steps` ({kind, arm, start, duration, frame: its first frame}),
// `duration`, and `frames` ({step: s between frames, links: linkPoses, object: its pose}), the
// robot every frame_step of each step (TimedPath::sample), the object where the plan carries it.
nlohmann::json timelineView(const geometry::RobotModel& robot, const planning::Plan& plan,
                            const execution::TimedPlan& timed, const geometry::Pose& T_world_object_initial,
                            double frame_step);

std::vector<double> poseArray(const geometry::Pose& T);

}  // namespace cellplan::console
