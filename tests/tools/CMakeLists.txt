add_executable(test_tools test_step_metrics.cpp)
target_link_libraries(test_tools PRIVATE maglev_review GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_tools DISCOVERY_TIMEOUT 30 PROPERTIES LABELS tools)
