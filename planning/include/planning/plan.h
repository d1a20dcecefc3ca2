#pragma once
// A manipulation plan (plan.json, DESIGN.md): the ordered steps of grasping, carrying, placing,
// re-grasping and handing over, each a joint-space path of full robot configurations.

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/pose.h"
#include "geometry/robot_model.h"

namespace cellplan::planning {

enum class StepKind { kTransit, kTransfer, kApproach, kRetreat, kGrasp, kRelease, kHandover };
std::string_view toString(StepKind kind);
// Only a hand moves (closes on the object or opens off it): grasp, release, hand-over.
inline bool isHandAction(StepKind kind) {
  return kind == StepKind::kGrasp || kind == StepKind::kRelease || kind == StepKind::kHandover;
}

struct PlanStep {
  StepKind kind = StepKind::kTransit;
  std::string arm;                    // the arm that moves or acts ("right", "left"; "both" for a hand-over)
  std::optional<int> grasp;           // grasp id held or taken
  std::optional<int> placement;       // placement id left or reached
  std::vector<Eigen::VectorXd> path;  // full configurations in the robot's variable order, at least one
  std::optional<int> other_grasp{};   // the other hand's grasp id, while both hands are on the object
};

struct Plan {
  std::string style;  // right, left, handover, place-regrasp, bimanual...
  std::vector<PlanStep> steps;
  // The cell the plan was made in (scene.json), so that every route to a robot checks its motion
  // against the same obstacles. Absolute in memory; in plan.json relative to the plan's folder
  // when it lies below it. Empty: not known (a plan made by hand): then only the robot's own
  // limits and self-collision can be checked, and the tools say so.
  std::filesystem::path scene;
  // The object it handles, so that the same checks see it where it rests and in the hand: its mesh
  // (as `scene`, absolute in memory), the scale to metres and where it starts (T_world_object).
  struct Object {
    std::filesystem::path mesh;
    double scale = 1.0;
    geometry::Pose initial = geometry::Pose::Identity();
  };
  std::optional<Object> object;
  std::map<std::string, double> stats;  // time per phase (s), graph sizes, re-grasps, collision checks
};

// plan.json names the robot it was made for ("robot": its name); a plan for another robot is
// refused (one without the field, written before it, is read for any robot of its joints).
// Throws InputError naming the step and the problem: joints that do not match the robot,
// a configuration of the wrong size, a value that is not finite or outside the joint limits,
// an unknown step kind, a scene that is named but not there.
Plan readPlan(const std::filesystem::path& file, const geometry::RobotModel& robot);
void writePlan(const std::filesystem::path& file, const geometry::RobotModel& robot, const Plan& plan);

}  // namespace cellplan::planning
