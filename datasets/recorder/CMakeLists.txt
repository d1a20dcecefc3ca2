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
  src/shading.cpp
)
target_include_directories(cellplan_recorder PUBLIC include)
target_link_libraries(cellplan_recorder
  PUBLIC cellplan::perception cellplan::geometry
  PRIVATE cellplan_warnings CGAL::CGAL nlohmann_json::nlohmann_json)

add_executable(cellplan-record src/main.cpp)
target_link_libraries(cellplan-record PRIVATE cellplan_recorder CLI11::CLI11 cellplan_warnings)
