add_library(cellplan_planning
  src/reachability.cpp
)
add_library(cellplan::planning ALIAS cellplan_planning)
target_include_directories(cellplan_planning PUBLIC include)
target_link_libraries(cellplan_planning PUBLIC cellplan::geometry PRIVATE cellplan_warnings)
