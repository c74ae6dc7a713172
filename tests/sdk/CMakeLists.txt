# The controller SDK (issue 17). Label `sdk`.

# The example's law from its own sources, on the rig its YAML names (no install needed).
add_executable(test_sdk_lead_lag test_lead_lag.cpp ${CMAKE_SOURCE_DIR}/examples/my_controller/lead_lag.cpp)
target_link_libraries(test_sdk_lead_lag PRIVATE maglev_config maglev_core maglev_design yaml-cpp
                                                maglev_test_alloc GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_sdk_lead_lag DISCOVERY_TIMEOUT 30 PROPERTIES LABELS sdk)
