# Tests of maglev_control: paper 002's compensator designs and their closed loops on the AMB rotor.
add_executable(test_control
  test_amb_design.cpp
  test_amb_regulation.cpp
  test_amb_no_allocation.cpp)
target_link_libraries(test_control PRIVATE maglev_control GTest::gtest_main maglev_warnings)
target_include_directories(test_control PRIVATE ${CMAKE_SOURCE_DIR})
include(GoogleTest)
gtest_discover_tests(test_control DISCOVERY_TIMEOUT 30)
