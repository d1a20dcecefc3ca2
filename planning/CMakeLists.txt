add_library(cellplan_planning
  src/bimanual_grasps.cpp
  src/closed_chain.cpp
  src/closed_chain_edge_planner.cpp
  src/grasp_planner.cpp
  src/grasp_reachability.cpp
  src/hand_model.cpp
  src/edge_planner.cpp
  src/graph_builder.cpp
  src/graph_search.cpp
  src/leg_objects.cpp
  src/manipulation_graph.cpp
  src/manipulation_planner.cpp
  src/motion_planner.cpp
  src/object_carry.cpp
  src/object_model.cpp
  src/placement_planner.cpp
  src/plan_assembly.cpp
  src/plan_io.cpp
  src/planning_io.cpp
  src/reachability.cpp
  src/stable_poses.cpp
  src/support_check.cpp
  src/task_io.cpp
  src/task_planner.cpp
)
add_library(cellplan::planning ALIAS cellplan_planning)
# Position independent: the ROS module (execution/src/ros/ros_module.h) carries its own copy.
set_target_properties(cellplan_planning PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(cellplan_planning PUBLIC include)
target_link_libraries(cellplan_planning PUBLIC cellplan::geometry PRIVATE cellplan_warnings nlohmann_json::nlohmann_json ${CELLPLAN_OMPL_LIBRARY})
# OMPL's config defines no target; its headers are SYSTEM so its warnings are not ours.
target_include_directories(cellplan_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
