# The cell job shared by every front end (run, batch, bench, the console): perceive for a task,
# plan, execute on the cell's controller, with typed events and states.
add_library(cellplan_cell
  src/cell_controller.cpp
  src/cell_job.cpp
  src/cell_stages.cpp
  src/job_summary.cpp
  src/task_objects.cpp
)
add_library(cellplan::cell ALIAS cellplan_cell)
target_include_directories(cellplan_cell PUBLIC include)
target_link_libraries(cellplan_cell PUBLIC cellplan::perception cellplan::planning cellplan::execution cellplan::geometry
  PRIVATE nlohmann_json::nlohmann_json cellplan_warnings)
