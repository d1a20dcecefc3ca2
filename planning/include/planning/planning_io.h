#pragma once
// grasps.json and placements.json (DESIGN.md): what the grasp and placement planners start the
// manipulation graph with, written for a person to inspect. Poses are {"xyz": [m], "rpy": [rad]}.

#include <filesystem>
#include <vector>

#include "planning/bimanual_grasps.h"
#include "planning/grasp_planner.h"
#include "planning/grasp_reachability.h"
#include "planning/placement_planner.h"

namespace cellplan::planning {

// With pairs (grasps --both): "pairs": [{id, grasps: [first, second], distance, shares: [first,
// second], score}], the grasps by id, the shares the parts of the weight on each hand.
void writeGrasps(const std::filesystem::path& file, const ObjectModel& object, const HandModel& hand,
                 const GraspSet& grasps, const std::vector<GraspPair>* pairs = nullptr);

struct PlacementReport {
  std::vector<StablePose> stable_poses;
  std::vector<Placement> placements;
  std::vector<ReachableGrasp> reachable;  // may be empty: not computed
};
void writePlacements(const std::filesystem::path& file, const ObjectModel& object, const PlacementReport& report);

}  // namespace cellplan::planning
