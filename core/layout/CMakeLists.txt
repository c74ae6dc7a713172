# maglev_layout: paper 003's magnet-layout objective and GA on the FDM plate. Eigen only.
add_library(maglev_layout STATIC
  free_plate_green.cpp
  unit_supports.cpp
  direct_supported_solve.cpp
  deflection_cost.cpp
  layout_constraints.cpp
  magnet_sites.cpp
  layout_objective.cpp
  layout_search_space.cpp
  genetic_search.cpp
  superpose.cpp)
target_include_directories(maglev_layout PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../..)
target_link_libraries(maglev_layout PUBLIC maglev_flexible_plate PRIVATE maglev_warnings)
target_compile_features(maglev_layout PUBLIC cxx_std_20)
# The one hot loop of the GA (superpose.cpp): -O3 vectorises it (the -O2 cost model does not).
set_source_files_properties(superpose.cpp PROPERTIES COMPILE_OPTIONS "-O3")
