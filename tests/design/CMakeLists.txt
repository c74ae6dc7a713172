# Unit tests of maglev_design against independent references (closed forms, RK4, brute force); the
# ball of core/ball/ (maglev_core) is their common test plant.
add_executable(test_design
  test_c2d.cpp
  test_care.cpp
  test_expm.cpp
  test_hinf.cpp
  test_hinf_dia.cpp
  test_lti.cpp
  test_margins.cpp
  test_place.cpp
  test_sampled_loop.cpp
  test_servo.cpp)
target_link_libraries(test_design PRIVATE maglev_design maglev_core GTest::gtest_main maglev_warnings)
include(GoogleTest)
gtest_discover_tests(test_design DISCOVERY_TIMEOUT 30)
