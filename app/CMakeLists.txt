add_executable(cellplan
  src/main.cpp
  src/configuration_input.cpp
  src/execute_command.cpp
  src/object_commands.cpp
  src/robot_commands.cpp
)
target_compile_definitions(cellplan PRIVATE CELLPLAN_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")
target_link_libraries(cellplan PRIVATE cellplan::execution cellplan::planning cellplan::geometry CLI11::CLI11 nlohmann_json::nlohmann_json cellplan_warnings)
