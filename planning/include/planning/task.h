#pragma once
// A manipulation task (task.json, DESIGN.md): the cell, the robot, the object and where it is,
// and where it must go, as an exact pose or as an operator gives it (a point on a surface, with
// optionally a yaw and the face down); planner options. Paths are relative to the task file.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "geometry/input_checks.h"
#include "geometry/pose.h"
#include "planning/bimanual_grasps.h"
#include "planning/object_model.h"
#include "planning/placement_planner.h"

namespace cellplan::planning {

// The planner's time limit, from a task or the command line: a query needs some time, and an
// hour is beyond any cell job (the planner is not interruptible in between).
inline constexpr geometry::NumberRange kPlannerTimeLimit{0.01, 3600};

struct PlannerOptions {
  std::uint64_t seed = 1;
  double time_limit = 10.0;         // s for the whole plan
  std::vector<std::string> styles;  // allowed styles (right, left, handover, place-regrasp, bimanual); empty: all
  Hands hands = Hands::kAny;        // "hands": one, both or any (a long or fragile part: both)
};

struct Task {
  std::filesystem::path source;
  std::string name;
  std::filesystem::path scene;
  std::filesystem::path robot;
  std::filesystem::path object_mesh;
  ObjectOptions object;
  geometry::Pose initial_pose;                // T_world_object
  std::optional<geometry::Pose> target_pose;  // an exact target...
  std::optional<PlacementTarget> target;      // ...or an operator's
  PlannerOptions options;
};

// Throws InputError naming the file and the field: JSON over 256 MiB or nested over 64 levels,
// positions not finite within 100 m, angles beyond +-100 rad, scale outside [1e-6, 1e3], mass
// outside [1e-4, 100] kg, a time limit outside kPlannerTimeLimit, a seed not a whole number >= 0.
Task readTask(const std::filesystem::path& file);

}  // namespace cellplan::planning
