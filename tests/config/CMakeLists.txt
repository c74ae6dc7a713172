add_executable(test_config test_rig_config.cpp test_controller_config.cpp test_scenario.cpp
  test_plant_registry.cpp test_controller_plugin.cpp)
target_link_libraries(test_config PRIVATE maglev_config GTest::gtest_main maglev_warnings)
target_compile_definitions(test_config PRIVATE MAGLEV_TEST_PLUGIN_DIR="${MAGLEV_TEST_PLUGIN_DIR}")
add_dependencies(test_config maglev_test_plugins)
gtest_discover_tests(test_config DISCOVERY_TIMEOUT 30 PROPERTIES LABELS config)
