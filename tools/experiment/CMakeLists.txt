# tools/experiment: `maglev-experiment`, scripted experiments on real processes (README.md).
add_library(maglev_experiment STATIC experiment_file.cpp runner.cpp report.cpp)
target_include_directories(maglev_experiment PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_experiment
  PUBLIC maglev_config maglev_review maglev_review_sensitivity maglev_supervisor_process
         maglev_child_process
  PRIVATE nlohmann_json::nlohmann_json maglev_warnings)
add_executable(maglev-experiment main.cpp)
target_link_libraries(maglev-experiment PRIVATE maglev_experiment maglev_warnings)
# It starts these from its own directory.
add_dependencies(maglev-experiment plant_server controller_node supervisor maglev-recorder)
