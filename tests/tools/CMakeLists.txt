add_executable(test_tools test_step_metrics.cpp test_recover.cpp test_compare.cpp)
target_link_libraries(test_tools PRIVATE maglev_review GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_tools DISCOVERY_TIMEOUT 30 PROPERTIES LABELS tools)
# maglev-design run as a subprocess (JSON and YAML mode) and the pid/state_space registry types.
add_executable(test_design_tool test_maglev_design.cpp test_linear_controllers.cpp
  test_design_multichannel.cpp)
target_link_libraries(test_design_tool PRIVATE maglev_config nlohmann_json::nlohmann_json GTest::gtest_main maglev_warnings)
target_compile_definitions(test_design_tool PRIVATE MAGLEV_DESIGN_BIN="$<TARGET_FILE:maglev-design>")
add_dependencies(test_design_tool maglev-design)
gtest_discover_tests(test_design_tool DISCOVERY_TIMEOUT 30 PROPERTIES LABELS tools)

# The sensitivity estimate and its sampled-loop model, on in-process closed loops of the shipped
# rigs, controllers and injection scenarios.
add_executable(test_sensitivity test_sensitivity.cpp)
target_link_libraries(test_sensitivity PRIVATE maglev_review_sensitivity maglev_config GTest::gtest_main
                                               maglev_warnings)
target_compile_definitions(test_sensitivity PRIVATE MAGLEV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                   MAGLEV_DESIGN_BIN="$<TARGET_FILE:maglev-design>")
add_dependencies(test_sensitivity maglev-design)
gtest_discover_tests(test_sensitivity DISCOVERY_TIMEOUT 30 PROPERTIES LABELS tools)

# maglev-layout run as a subprocess: reproducible CSVs on any thread count, the written rig, bad
# input (issue 16).
add_executable(test_maglev_layout test_maglev_layout.cpp)
target_link_libraries(test_maglev_layout PRIVATE maglev_config maglev_child_process GTest::gtest_main
                                                 maglev_warnings)
target_compile_definitions(test_maglev_layout PRIVATE MAGLEV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           MAGLEV_LAYOUT_BIN="$<TARGET_FILE:maglev-layout>")
add_dependencies(test_maglev_layout maglev-layout)
gtest_discover_tests(test_maglev_layout DISCOVERY_TIMEOUT 30 PROPERTIES LABELS tools)
