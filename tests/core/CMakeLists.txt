# Unit tests of maglev_core: model against the paper's numbers, designs, closed loops, disturbances,
# the PID and state-space laws, and no allocation on the 10 kHz path (maglev_test_alloc:
# tests/common/limit_malloc.h). The laws' tests design through maglev_design.
add_executable(test_core
  test_ball_plant.cpp
  test_ball_drive.cpp
  test_servo_design.cpp
  test_pd_design.cpp
  test_closed_loop.cpp
  test_no_allocation.cpp
  test_disturbance.cpp
  test_injection.cpp
  test_pid_controller.cpp
  test_state_space_controller.cpp)
target_link_libraries(test_core PRIVATE maglev_core maglev_test_alloc GTest::gtest_main
                                        maglev_warnings)
include(GoogleTest)
gtest_discover_tests(test_core DISCOVERY_TIMEOUT 30)
