# Trajectories, time parameterisation and the HiroNX execution interface.
# Header-only placeholder until its sources land (issue 6); keeps the dependency graph in place.
add_library(cellplan_execution INTERFACE)
add_library(cellplan::execution ALIAS cellplan_execution)
target_link_libraries(cellplan_execution INTERFACE cellplan::planning)
