add_library(cellplan_geometry
  src/arm_ik.cpp
  src/collision_world.cpp
  src/convex_hull.cpp
  src/fcl_shapes.cpp
  src/file_io.cpp
  src/kinematics.cpp
  src/mesh_io.cpp
  src/mesh_properties.cpp
  src/motion_bound.cpp
  src/module_loader.cpp
  src/png_io.cpp
  src/polygon2d.cpp
  src/pose.cpp
  src/robot_description_reader.cpp
  src/robot_model.cpp
  src/scene.cpp
  src/segment_check.cpp
  src/self_collision.cpp
  src/shape.cpp
  src/urdf_reader.cpp
)
add_library(cellplan::geometry ALIAS cellplan_geometry)
# Position independent: the modules (geometry/module_loader.h) carry their own copy.
set_target_properties(cellplan_geometry PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(cellplan_geometry PUBLIC include)
target_include_directories(cellplan_geometry SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(cellplan_geometry
  PUBLIC Eigen3::Eigen
  PRIVATE cellplan_warnings CGAL::CGAL fcl assimp::assimp nlohmann_json::nlohmann_json ${urdfdom_LIBRARIES} tinyxml PNG::PNG ${CMAKE_DL_LIBS})
