add_executable(test_controller_node
  test_controller_host.cpp
  test_bumpless_switch.cpp
  test_command_trace.cpp
  test_no_allocation.cpp
  test_id_claim.cpp
  test_paper_controller_hosts.cpp
  test_plugin_host.cpp)
target_link_libraries(test_controller_node PRIVATE maglev_controller_node maglev_config
                                                   maglev_test_alloc GTest::gtest_main
                                                   maglev_warnings)
target_compile_definitions(test_controller_node PRIVATE
                           MAGLEV_TEST_PLUGIN_DIR="${MAGLEV_TEST_PLUGIN_DIR}")
add_dependencies(test_controller_node maglev_test_plugins)
gtest_discover_tests(test_controller_node DISCOVERY_TIMEOUT 30 PROPERTIES LABELS controller_node)

# The process itself over real DDS (shared memory), driven by a fake plant in lockstep.
add_executable(test_controller_node_process test_node_process.cpp)
target_link_libraries(test_controller_node_process PRIVATE maglev_transport GTest::gtest_main
                                                           maglev_warnings)
target_compile_definitions(test_controller_node_process
                           PRIVATE CONTROLLER_NODE_BINARY="$<TARGET_FILE:controller_node>")
add_dependencies(test_controller_node_process controller_node)
gtest_discover_tests(test_controller_node_process DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 120 LABELS "controller_node;transport")
