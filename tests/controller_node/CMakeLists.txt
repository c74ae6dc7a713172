add_executable(test_controller_node
  test_controller_host.cpp
  test_bumpless_switch.cpp
  test_command_trace.cpp
  test_no_allocation.cpp)
target_link_libraries(test_controller_node PRIVATE maglev_controller_node maglev_config
                                                   GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_controller_node DISCOVERY_TIMEOUT 30 PROPERTIES LABELS controller_node)
