#pragma once
// A path through the manipulation graph as a plan (its steps, its style, the components it goes
// through), and the graph drawn by component (Graphviz).

#include <string>
#include <vector>

#include "planning/manipulation_graph.h"
#include "planning/manipulation_planner.h"

namespace cellplan::planning {

// The plan's steps from the planned edges; step.grasp ids are the problem's grasp ids.
void assemblePlan(const ManipulationGraph& graph, const std::vector<Grasp>& grasps, const std::vector<EdgeId>& path,
                  ManipulationResult& result);

// The style a path makes: one arm's name; bimanual (both hands carry it), handover,
// place-regrasp, or two of them joined by '+'.
std::string styleOf(const ManipulationGraph& graph, const std::vector<EdgeId>& path);

// The component graph; `solution` (the plan's edges, empty without one) in red.
std::string graphviz(const ManipulationGraph& graph, const std::vector<EdgeId>& solution);

}  // namespace cellplan::planning
