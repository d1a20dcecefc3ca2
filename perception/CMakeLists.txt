# Depth datasets to clouds, fusion, filtering, plane and cluster segmentation (PCL).
# Header-only placeholder until its sources land (issue 3); keeps the dependency graph in place.
add_library(cellplan_perception INTERFACE)
add_library(cellplan::perception ALIAS cellplan_perception)
target_link_libraries(cellplan_perception INTERFACE cellplan::geometry)
