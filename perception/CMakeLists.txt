# Depth datasets to clouds, the robot self-filter, fusion, occupancy (OctoMap), filtering, plane and
# cluster segmentation (PCL), obstacle polyhedra. PCL, OpenCV, OctoMap and yaml-cpp stay private:
# the public headers speak Eigen and our types.
add_library(cellplan_perception
  src/bag_dataset.cpp
  src/camera.cpp
  src/cloud_normals.cpp
  src/cloud_ops.cpp
  src/dataset.cpp
  src/depth_image.cpp
  src/frame_reader.cpp
  src/joint_states.cpp
  src/obstacles.cpp
  src/model_registration.cpp
  src/objects.cpp
  src/occupancy.cpp
  src/pcd_file.cpp
  src/perceive.cpp
  src/perceive_client.cpp
  src/robot_filter.cpp
  src/support_surfaces.cpp
  src/text_listing.cpp
)
add_library(cellplan::perception ALIAS cellplan_perception)
# GCC 12 warns (-Warray-bounds, an error here) inside Eigen's umeyama(), which PCL's ICP
# instantiates in this file: a 16-byte SSE packet load of a 12-byte Vector3f in Eigen's own code,
# not ours. Off for this one file only.
set_source_files_properties(src/model_registration.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)
target_include_directories(cellplan_perception PUBLIC include)
target_include_directories(cellplan_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(cellplan_perception PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(cellplan_perception
  PUBLIC cellplan::geometry
  PRIVATE cellplan_warnings CGAL::CGAL yaml-cpp nlohmann_json::nlohmann_json
          pcl_common pcl_filters pcl_search pcl_features pcl_segmentation pcl_sample_consensus
          opencv_core opencv_imgproc ${OCTOMAP_LIBRARIES})

# The bag reader's ROS part (bag/bag_module.h): C++17 (ROS 1's headers), a module perception loads
# with dlopen on the first bag, so that no command loads rosbag and tf2 at start-up.
add_library(cellplan_bag_module MODULE bag/bag_module.cpp bag/bag_structure.cpp bag/message_layout.cpp)
target_include_directories(cellplan_bag_module PRIVATE ${PROJECT_SOURCE_DIR}/geometry/include)
target_link_libraries(cellplan_bag_module PRIVATE cellplan_warnings)
cellplan_ros_target(cellplan_bag_module cellplan_rosbag)
target_link_libraries(cellplan_bag_module PRIVATE cellplan_ros1)
# bz2 chunks decompressed by the bag's structure check (bag/bag_structure.h); lz4 by roslz4.
find_package(BZip2 REQUIRED)
target_link_libraries(cellplan_bag_module PRIVATE BZip2::BZip2)
add_dependencies(cellplan_perception cellplan_bag_module)
# Each module's path only in the source that loads it: ccache then serves the others to any clone.
set_source_files_properties(src/bag_dataset.cpp PROPERTIES
  COMPILE_DEFINITIONS CELLPLAN_BAG_MODULE="$<TARGET_FILE:cellplan_bag_module>")

# Perceiving itself (perceive.cpp and what it calls: PCL, OpenCV, OctoMap, CGAL) as a module that
# perceive() loads on first use (module/perception_module.h): a command that never perceives does
# not load those libraries. The module carries its own copy of this archive and geometry's, whose
# symbols it keeps to itself (--exclude-libs); both are position independent for it.
set_target_properties(cellplan_perception PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(cellplan_perception_module MODULE module/perception_module.cpp)
target_link_libraries(cellplan_perception_module PRIVATE cellplan_perception cellplan_warnings)
target_link_options(cellplan_perception_module PRIVATE LINKER:--exclude-libs,ALL LINKER:--no-undefined)
set_source_files_properties(src/perceive_client.cpp PROPERTIES
  COMPILE_DEFINITIONS CELLPLAN_PERCEPTION_MODULE="$<TARGET_FILE:cellplan_perception_module>")
