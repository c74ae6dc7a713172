# Unit tests of maglev_rigid_plants: plate on four magnets (paper 001), AMB rotor (paper 002).
add_executable(test_rigid_plants
  test_amb_rotor.cpp
  test_magnet_plate_plant.cpp
  test_magnet_plate_pid.cpp
  test_no_allocation.cpp)
target_link_libraries(test_rigid_plants PRIVATE maglev_rigid_plants maglev_test_alloc
  GTest::gtest_main maglev_warnings)
include(GoogleTest)
gtest_discover_tests(test_rigid_plants DISCOVERY_TIMEOUT 30)
# The "magnet_plate" rig-file type (config/magnet_plate_type.*), apart so the plant tests above do
# not depend on yaml-cpp.
add_executable(test_magnet_plate_config test_magnet_plate_config.cpp)
target_link_libraries(test_magnet_plate_config PRIVATE maglev_config GTest::gtest_main
  maglev_warnings)
gtest_discover_tests(test_magnet_plate_config DISCOVERY_TIMEOUT 30)
