#pragma once
// Whether a task can be started and ended at all: the object resting at its start (on a support
// surface, in a stable pose, clear of the cell and of the robot at home), and which arms reach it
// there and at the target's candidate placements. "Reach" is what the manipulation graph needs of
// a place: a collision-free grasp (planning::reachableGrasps) from which the hand also lifts the
// object straight off its support. What a suite keeps a task for; not a plan.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "planning/task.h"

namespace cellplan::app {

// Per arm: how many grasps reach the object at its start, or how many target placements it reaches.
using ArmCounts = std::map<std::string, int>;

struct StartRest {
  std::optional<std::string> surface;  // the support surface it rests on
  std::optional<int> stable_pose;      // the object's stable pose it rests in
  bool clear_of_cell = false;
  bool clear_of_robot = false;  // of the robot at home, where plans start and end
};

struct TaskCheck {
  std::string task;
  int grasps = 0;
  bool home_clear = false;  // the robot at home clear of the cell
  StartRest start;
  ArmCounts start_arms;
  int targets = 0;                    // candidate placements of the target
  int targets_clear = 0;              // of them, clear of the robot at home
  std::string no_target_reason;       // when there is no candidate
  ArmCounts target_arms;              // over the clear candidates
  std::vector<std::string> problems;  // empty: the object can be taken at its start and put at the target

  bool reachable() const { return problems.empty(); }
  // No arm reaches both ends: the object must change hands (a hand-over, or put down and re-grasped).
  bool needsChangeOfHands() const;
};

// Throws InputError for a bad task, scene, robot or object file.
TaskCheck checkTask(const planning::Task& task);

}  // namespace cellplan::app
