# The dataset recorder: renders a described cell through a Kinect v1 model into the TUM RGB-D
# layout (datasets/recordings/README.md). The library holds the testable parts; CGAL stays in its
# sources, PNG files are geometry's (geometry/png_io.h).

add_library(cellplan_recorder STATIC
  src/camera_path.cpp
  src/dataset_writer.cpp
  src/ground_truth.cpp
  src/kinect_model.cpp
  src/png_io.cpp
  src/ray_caster.cpp
  src/recording.cpp
  src/recording_bag.cpp
  src/shading.cpp
)
target_include_directories(cellplan_recorder PUBLIC include)
target_link_libraries(cellplan_recorder
  PUBLIC cellplan::perception cellplan::geometry
  PRIVATE cellplan_warnings CGAL::CGAL nlohmann_json::nlohmann_json cellplan_recorder_bag)

# The bag writer speaks ROS: C++17, behind recorder/bag_writer.h.
add_library(cellplan_recorder_bag STATIC src/bag_writer.cpp)
target_include_directories(cellplan_recorder_bag PUBLIC include PRIVATE ${PROJECT_SOURCE_DIR}/geometry/include)
target_link_libraries(cellplan_recorder_bag PUBLIC Eigen3::Eigen PRIVATE cellplan_warnings)
cellplan_ros_target(cellplan_recorder_bag cellplan_rosbag)
target_link_libraries(cellplan_recorder_bag PRIVATE cellplan_ros1)

add_executable(cellplan-record src/main.cpp)
target_link_libraries(cellplan-record PRIVATE cellplan_recorder CLI11::CLI11 cellplan_warnings)
