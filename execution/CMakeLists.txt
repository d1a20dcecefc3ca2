# Trajectories, time parameterisation and the HiroNX execution interface.
add_library(cellplan_execution
  src/command_check.cpp
  src/dry_run_controller.cpp
  src/execution_events.cpp
  src/executor.cpp
  src/motion_check.cpp
  src/pos_file.cpp
  src/ros_module_client.cpp
  src/simulator.cpp
  src/simulator_motion.cpp
  src/simulator_object.cpp
  src/simulator_client.cpp
  src/simulator_process.cpp
  src/time_parameterization.cpp
  src/timed_plan.cpp
  src/trajectory_io.cpp
)
add_library(cellplan::execution ALIAS cellplan_execution)
set_target_properties(cellplan_execution PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(cellplan_execution PUBLIC include)
target_link_libraries(cellplan_execution PUBLIC cellplan::planning cellplan::geometry
  PRIVATE cellplan_warnings nlohmann_json::nlohmann_json Threads::Threads)

# The real cell through ROS 1 (C++17, see cmake/Ros1.cmake): the ROS controller, hironx-sim's ROS
# server and the plan's bag export, behind headers without ROS types (ros_controller.h,
# ros_simulator.h, bag_export.h). The messages Debian lacks are generated from execution/ros_msgs.
include(${PROJECT_SOURCE_DIR}/cmake/RosMessages.cmake)
cellplan_ros_messages(cellplan_ros_messages ROOT ${CMAKE_CURRENT_SOURCE_DIR}/ros_msgs
  FILES
    control_msgs/msg/JointTolerance.msg
    control_msgs/action/FollowJointTrajectory.action
    object_recognition_msgs/msg/ObjectType.msg
    moveit_msgs/msg/CollisionObject.msg
    moveit_msgs/msg/AttachedCollisionObject.msg
    moveit_msgs/msg/RobotState.msg
    moveit_msgs/msg/RobotTrajectory.msg
    moveit_msgs/msg/DisplayTrajectory.msg
    cellplan_msgs/srv/SetHandWidth.srv
  DEPENDS std_msgs geometry_msgs trajectory_msgs actionlib_msgs sensor_msgs shape_msgs)
add_library(cellplan_execution_ros
  src/ros/bag_export.cpp
  src/ros/ros_controller.cpp
  src/ros/ros_simulator.cpp
  src/ros/ros_wire.cpp
)
add_library(cellplan::execution_ros ALIAS cellplan_execution_ros)
target_include_directories(cellplan_execution_ros PRIVATE src)
target_link_libraries(cellplan_execution_ros PUBLIC cellplan::execution PRIVATE cellplan_ros_messages cellplan_rosbag cellplan_warnings Threads::Threads)
cellplan_ros_target(cellplan_execution_ros cellplan_ros1)
set_target_properties(cellplan_execution_ros PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ... and all of it as the ROS module (src/ros/ros_module.h), which ros_module_client.cpp loads on the
# first use of the real cell's interface: no command that never speaks ROS loads ROS 1. The module
# keeps the symbols of the archives it carries (this project's and ROS's) to itself.
add_library(cellplan_ros_module MODULE src/ros/ros_module.cpp)
target_include_directories(cellplan_ros_module PRIVATE src)
target_link_libraries(cellplan_ros_module PRIVATE cellplan_execution_ros cellplan_warnings)
cellplan_ros_target(cellplan_ros_module cellplan_ros1)
target_link_options(cellplan_ros_module PRIVATE LINKER:--exclude-libs,ALL LINKER:--no-undefined)
# The module's path only in the source that loads it: ccache then serves the others to any clone.
set_source_files_properties(src/ros_module_client.cpp PROPERTIES
  COMPILE_DEFINITIONS CELLPLAN_ROS_MODULE="$<TARGET_FILE:cellplan_ros_module>")
