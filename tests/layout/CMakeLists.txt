# Unit tests of maglev_layout: the superposed objective against direct solves, the GA.
add_executable(test_layout
  test_layout_objective.cpp
  test_layout_search.cpp)
target_link_libraries(test_layout PRIVATE maglev_layout GTest::gtest_main maglev_warnings)
include(GoogleTest)
gtest_discover_tests(test_layout DISCOVERY_TIMEOUT 30)
