# Multi-process tests over real Fast DDS (lockstep mode); they need every executable built.
add_executable(test_integration test_loop_integration.cpp test_rig_models_integration.cpp test_provenance.cpp test_security.cpp
                                test_recording_faults.cpp test_review.cpp test_gateway.cpp
                                test_gateway_recordings.cpp test_gateway_rigs.cpp
                                test_experiment_attach.cpp test_plugin_integration.cpp
                                system_fixture.cpp)
target_link_libraries(test_integration PRIVATE maglev_child_process maglev_transport maglev_review maglev_config
                                               maglev_dashboard_gateway Boost::boost
                                               nlohmann_json::nlohmann_json GTest::gtest_main
                                               maglev_warnings)
target_compile_definitions(test_integration PRIVATE MAGLEV_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                                                    MAGLEV_FOXGLOVE_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/foxglove"
                                                    MAGLEV_TEST_PLUGIN_DIR="${MAGLEV_TEST_PLUGIN_DIR}")
add_dependencies(test_integration plant_server controller_node supervisor maglev-review
                 maglev-gateway maglev-experiment maglev_test_plugins)
gtest_discover_tests(test_integration DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300 LABELS integration RUN_SERIAL TRUE)

# The same loop with the plant behind rig I/O: plant_server --io udp and maglev-rig-emulator.
add_executable(test_udp_integration test_udp_rig_integration.cpp system_fixture.cpp)
target_link_libraries(test_udp_integration PRIVATE maglev_child_process maglev_transport GTest::gtest_main maglev_warnings)
target_compile_definitions(test_udp_integration PRIVATE MAGLEV_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_udp_integration plant_server controller_node supervisor maglev-rig-emulator)
gtest_discover_tests(test_udp_integration DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300 LABELS integration RUN_SERIAL TRUE)

# The fault matrix (issue "fault isolation"): kills, stops and restarts in lockstep and paced mode.
# Its own executable so tests/faults/run.sh can repeat it alone; the same properties otherwise.
add_executable(test_fault_matrix test_fault_matrix.cpp system_fixture.cpp)
target_link_libraries(test_fault_matrix PRIVATE maglev_child_process maglev_transport maglev_review maglev_config GTest::gtest_main
                                                maglev_warnings)
target_compile_definitions(test_fault_matrix PRIVATE MAGLEV_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                                                     MAGLEV_FOXGLOVE_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/foxglove")
add_dependencies(test_fault_matrix plant_server controller_node supervisor maglev-review)
gtest_discover_tests(test_fault_matrix DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300 LABELS "integration;faults"
                     RUN_SERIAL TRUE)

# The dashboard in a real browser (Debian's chromium driven by playwright-core) against the
# lockstep rig. Chromium missing is a failure that says so, not a skip.
if(MAGLEV_BUILD_WEB)
  find_program(MAGLEV_NODE node REQUIRED)
  add_executable(test_web_dashboard test_web_dashboard.cpp system_fixture.cpp)
  target_link_libraries(test_web_dashboard PRIVATE maglev_child_process maglev_transport maglev_review maglev_config
                                                   Boost::boost nlohmann_json::nlohmann_json
                                                   GTest::gtest_main maglev_warnings)
  target_compile_definitions(test_web_dashboard PRIVATE
    MAGLEV_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
    MAGLEV_FOXGLOVE_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/foxglove"
    MAGLEV_WEB_ROOT="${MAGLEV_WEB_ROOT}"
    MAGLEV_NODE="${MAGLEV_NODE}"
    MAGLEV_WEB_ARTIFACTS="${CMAKE_BINARY_DIR}/test-artifacts/dashboard")
  add_dependencies(test_web_dashboard plant_server controller_node supervisor maglev-gateway
                   dashboard_web)
  gtest_discover_tests(test_web_dashboard DISCOVERY_TIMEOUT 30
                       PROPERTIES TIMEOUT 300 LABELS "integration;dashboard;web" RUN_SERIAL TRUE)
endif()

# ISO 14839-3 sensitivity on the running loop: ball and AMB levitated under a multisine
# injection scenario (the ball also through rig I/O to the emulator), recorded, estimated and
# set against the sampled-loop model.
add_executable(test_sensitivity_integration test_sensitivity_integration.cpp system_fixture.cpp)
target_link_libraries(test_sensitivity_integration PRIVATE maglev_child_process maglev_transport
                                                           maglev_review_sensitivity
                                                           maglev_config GTest::gtest_main
                                                           maglev_warnings)
target_compile_definitions(test_sensitivity_integration PRIVATE
                           MAGLEV_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_sensitivity_integration plant_server controller_node supervisor
                 maglev-review maglev-rig-emulator)
gtest_discover_tests(test_sensitivity_integration DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300
                     LABELS integration RUN_SERIAL TRUE)

# A controller written only from idl/PROTOCOL.md (examples/raw_dds_controller) taken over live and
# handed back, against the real supervisor, plant and a controller_node.
add_executable(test_raw_dds_controller test_raw_dds_controller.cpp system_fixture.cpp)
target_link_libraries(test_raw_dds_controller PRIVATE maglev_child_process maglev_transport maglev_review
                                                      GTest::gtest_main maglev_warnings)
target_compile_definitions(test_raw_dds_controller PRIVATE MAGLEV_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                                                           MAGLEV_FOXGLOVE_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/foxglove")
add_dependencies(test_raw_dds_controller plant_server controller_node supervisor
                 maglev-raw-dds-controller)
gtest_discover_tests(test_raw_dds_controller DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300
                     LABELS integration RUN_SERIAL TRUE)
