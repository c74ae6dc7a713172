# maglev-experiment: its files (no processes) and whole runs on real processes in lockstep.
add_executable(test_experiment_file test_experiment_file.cpp)
target_link_libraries(test_experiment_file PRIVATE maglev_experiment GTest::gtest_main maglev_warnings)
target_compile_definitions(test_experiment_file PRIVATE MAGLEV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(test_experiment_file DISCOVERY_TIMEOUT 30 PROPERTIES LABELS tools)

add_executable(test_experiment_run test_experiment_run.cpp)
target_link_libraries(test_experiment_run PRIVATE maglev_child_process maglev_config
                      nlohmann_json::nlohmann_json GTest::gtest_main maglev_warnings)
target_compile_definitions(test_experiment_run PRIVATE MAGLEV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           MAGLEV_EXPERIMENT_BIN="$<TARGET_FILE:maglev-experiment>")
add_dependencies(test_experiment_run maglev-experiment)
gtest_discover_tests(test_experiment_run DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 300 LABELS integration RUN_SERIAL TRUE)

# Issue 16: the layout maglev-layout writes, flown under paper 003's noise next to the reference.
add_executable(test_layout_flight test_layout_flight.cpp)
target_link_libraries(test_layout_flight PRIVATE maglev_child_process nlohmann_json::nlohmann_json
                      GTest::gtest_main maglev_warnings)
target_compile_definitions(test_layout_flight PRIVATE MAGLEV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           MAGLEV_EXPERIMENT_BIN="$<TARGET_FILE:maglev-experiment>"
                           MAGLEV_LAYOUT_BIN="$<TARGET_FILE:maglev-layout>"
                           MAGLEV_DESIGN_BIN="$<TARGET_FILE:maglev-design>")
add_dependencies(test_layout_flight maglev-experiment maglev-layout maglev-design)
gtest_discover_tests(test_layout_flight DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 300 LABELS integration RUN_SERIAL TRUE)
