# Trajectories, time parameterisation and the HiroNX execution interface.
add_library(cellplan_execution
  src/command_check.cpp
  src/dry_run_controller.cpp
  src/executor.cpp
  src/motion_check.cpp
  src/pos_file.cpp
  src/simulator.cpp
  src/simulator_motion.cpp
  src/simulator_client.cpp
  src/simulator_process.cpp
  src/time_parameterization.cpp
  src/trajectory_io.cpp
)
add_library(cellplan::execution ALIAS cellplan_execution)
target_include_directories(cellplan_execution PUBLIC include)
target_link_libraries(cellplan_execution PUBLIC cellplan::planning cellplan::geometry
  PRIVATE cellplan_warnings nlohmann_json::nlohmann_json Threads::Threads)
