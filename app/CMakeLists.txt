# What the command-line programs share: default paths, configurations as typed.
add_library(cellplan_cli STATIC src/configuration_input.cpp)
target_include_directories(cellplan_cli PUBLIC src)
# The one source that holds a path of the clone (an absolute path in the other sources' compile
# lines would make ccache miss them in every other clone).
set_source_files_properties(src/configuration_input.cpp PROPERTIES
  COMPILE_DEFINITIONS CELLPLAN_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")
target_link_libraries(cellplan_cli PUBLIC cellplan::geometry CLI11::CLI11 PRIVATE cellplan_warnings)

# cell.yaml, the cell's settings as the command line's front ends (run, execute, ui) read them.
add_library(cellplan_settings STATIC src/cell_config.cpp)
target_include_directories(cellplan_settings PUBLIC src)
target_link_libraries(cellplan_settings PUBLIC cellplan::cell cellplan::planning cellplan::geometry
  PRIVATE cellplan_cli yaml-cpp cellplan_warnings)

# The run's report (report.html with the console's 3D view and JSON views, console/cell_views.h;
# pictures rasterised in software, plots, both drawn with OpenCV and written by geometry/png_io.h):
# a library so the tests can check what it draws.
add_library(cellplan_report STATIC src/report.cpp src/joint_plots.cpp src/shaded_view.cpp)
target_include_directories(cellplan_report PUBLIC src)
target_include_directories(cellplan_report SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cellplan_report PUBLIC cellplan::execution cellplan::perception cellplan::planning cellplan::geometry
  PRIVATE cellplan_cell_views opencv_core opencv_imgproc cellplan_warnings)

# A suite benchmark's figures (`cellplan bench --suite`): a library so the tests can check its arithmetic.
add_library(cellplan_suite STATIC src/suite_summary.cpp)
target_include_directories(cellplan_suite PUBLIC src)
target_link_libraries(cellplan_suite PUBLIC nlohmann_json::nlohmann_json PRIVATE cellplan_warnings)

add_executable(cellplan
  src/main.cpp
  src/batch_command.cpp
  src/batch_jobs.cpp
  src/batch_report.cpp
  src/child_process.cpp
  src/execute_command.cpp
  src/object_commands.cpp
  src/perceive_command.cpp
  src/plan_command.cpp
  src/run_command.cpp
  src/bench_command.cpp
  src/suite_bench.cpp
  src/robot_commands.cpp
  src/task_check.cpp
  src/task_check_command.cpp
  src/ui_command.cpp
)
target_link_libraries(cellplan PRIVATE cellplan_cli cellplan_settings cellplan::cell cellplan_report cellplan_suite cellplan::console cellplan::perception cellplan::execution cellplan::planning cellplan::geometry CLI11::CLI11
  nlohmann_json::nlohmann_json cellplan_warnings)
# Only the libraries the program's own code calls are loaded at start-up (--as-needed); perceiving
# and the ROS cell are modules loaded by the commands that use them (geometry/module_loader.h).
target_link_options(cellplan PRIVATE LINKER:--as-needed)
add_dependencies(cellplan cellplan_perception_module cellplan_ros_module)

# The simulated HiroNX controller (execution/include/execution/simulator.h has its protocol).
add_executable(hironx-sim src/hironx_sim_main.cpp)
target_link_libraries(hironx-sim PRIVATE cellplan_cli cellplan::execution cellplan::geometry CLI11::CLI11 cellplan_warnings)
target_link_options(hironx-sim PRIVATE LINKER:--as-needed)
add_dependencies(hironx-sim cellplan_ros_module)
