# Unit tests of maglev_core: model against the paper's numbers, designs, closed loops.
add_executable(test_core
  test_ball_plant.cpp
  test_ball_drive.cpp
  test_pole_placement.cpp
  test_servo_design.cpp
  test_pd_design.cpp
  test_closed_loop.cpp
  test_no_allocation.cpp)
target_link_libraries(test_core PRIVATE maglev_core GTest::gtest_main maglev_warnings)
include(GoogleTest)
gtest_discover_tests(test_core DISCOVERY_TIMEOUT 30)
# Own executable: it counts allocations too, and allocation_counter.h may be in one TU per binary.
add_executable(test_disturbance test_disturbance.cpp)
target_link_libraries(test_disturbance PRIVATE maglev_core GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_disturbance DISCOVERY_TIMEOUT 30 PROPERTIES LABELS core)
# PID and state-space laws: own executable, since its PID test includes the allocation counter.
add_executable(test_core_laws test_pid_controller.cpp test_state_space_controller.cpp)
target_link_libraries(test_core_laws PRIVATE maglev_design GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_core_laws DISCOVERY_TIMEOUT 30)
