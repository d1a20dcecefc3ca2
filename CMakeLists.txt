cmake_minimum_required(VERSION 3.22)
# C is enabled because PCL's config pulls VTK, whose MPI dependency needs it.
project(cellplan VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Warnings apply to our own targets only; third-party headers are SYSTEM includes.
add_library(cellplan_warnings INTERFACE)
target_compile_options(cellplan_warnings INTERFACE -Wall -Wextra -Wpedantic)
# CI builds treat warnings as errors (scripts/test.sh sets CELLPLAN_WERROR), except GCC 12's
# -Wmaybe-uninitialized, whose reports through std::optional in inlined code are false positives
# (GCC bug 80635): shown, not fatal.
option(CELLPLAN_WERROR "Treat compiler warnings as errors" OFF)
if(CELLPLAN_WERROR)
  target_compile_options(cellplan_warnings INTERFACE -Werror -Wno-error=maybe-uninitialized)
endif()

# Eigen must be found before fcl, or fcl's imported target is incomplete.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(CGAL REQUIRED)
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
# libpng reads and writes every PNG (geometry/png_io.h).
find_package(PNG REQUIRED)
# The product draws and rasterises with OpenCV; it reads and writes PNGs with libpng
# (geometry/png_io.h): imgcodecs, which loads 139 shared libraries (GDAL and its kin), is the tests'.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
# Only the PCL components perception's sources include: io, which brings VTK's 29 libraries
# among 67, is the tests' (perception reads PCD files itself, perception/src/pcd_file.h).
find_package(PCL 1.12 REQUIRED COMPONENTS common filters search kdtree features segmentation sample_consensus registration)
find_package(octomap REQUIRED)
find_package(ompl REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# OMPL's config lists Boost's development libraries too, which its Debian package does not need
# at link time (libompl.so carries its own dependencies): link the library alone.
find_library(CELLPLAN_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIRS} REQUIRED)
# ROS 1 for the real cell (bags, topics, actions): cellplan_ros1 and cellplan_rosbag.
include(cmake/Ros1.cmake)

add_subdirectory(geometry)
add_subdirectory(perception)
add_subdirectory(planning)
add_subdirectory(execution)
add_subdirectory(cell)
add_subdirectory(app)
add_subdirectory(console)
add_subdirectory(datasets/recorder)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
