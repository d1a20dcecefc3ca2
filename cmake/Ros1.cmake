# Debian's ROS 1 (Noetic-era packages, no catkin workspace): found through pkg-config, as plain
# libraries. Two interface targets, so that only the code that speaks ROS pays for it:
#   cellplan_ros1     roscpp, actionlib, tf2_ros and the message headers (topics, actions, tf)
#   cellplan_rosbag   reading and writing bag files, without a ROS master
#
# Debian's rosbag_storage.pc requires pluginlib, and Debian's pluginlib is the ROS 2 one (ament,
# no .pc, headers one folder deeper): the bag target therefore lists rosbag_storage's own libraries
# and the include folders of pluginlib's ROS 2 chain (class_loader, ament_index_cpp, rcpputils,
# rcutils) by hand. Bag files written this way are ordinary ROS 1 bags (format 2.0).
#
# C++17 only: the generated ROS 1 message headers use std::allocator<void>::rebind, which C++20
# removed. Code that includes ROS headers therefore lives in its own translation units, in a target
# built with CXX_STANDARD 17 (see cellplan_ros_target below), behind headers of our own that do
# not mention ROS, so the rest of the project stays C++20.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ROS1 REQUIRED IMPORTED_TARGET
  roscpp actionlib tf2_ros tf2 roscpp_serialization rostime cpp_common)

add_library(cellplan_ros1 INTERFACE)
target_link_libraries(cellplan_ros1 INTERFACE PkgConfig::ROS1)

find_library(CELLPLAN_ROSBAG_STORAGE rosbag_storage REQUIRED)
find_library(CELLPLAN_ROSLZ4 roslz4 REQUIRED)
find_library(CELLPLAN_CLASS_LOADER NAMES class_loader libclass_loader.so.3d REQUIRED)
pkg_check_modules(ROSBAG_SERIALIZATION REQUIRED IMPORTED_TARGET roscpp_serialization rostime cpp_common)
find_package(Boost REQUIRED COMPONENTS filesystem)
add_library(cellplan_rosbag INTERFACE)
target_include_directories(cellplan_rosbag SYSTEM INTERFACE
  /usr/include/pluginlib /usr/include/class_loader /usr/include/ament_index_cpp
  /usr/include/rcpputils /usr/include/rcutils)
target_link_libraries(cellplan_rosbag INTERFACE
  ${CELLPLAN_ROSBAG_STORAGE} ${CELLPLAN_ROSLZ4} ${CELLPLAN_CLASS_LOADER} console_bridge
  Boost::filesystem PkgConfig::ROSBAG_SERIALIZATION)

# Marks a target as ROS-speaking: C++17 (see above) and the given ROS interface target.
function(cellplan_ros_target target ros_interface)
  set_target_properties(${target} PROPERTIES CXX_STANDARD 17)
  target_link_libraries(${target} PRIVATE ${ros_interface})
endfunction()
