# Unit tests of maglev_flexible_plate: operator, statics, modes, modal plant (paper 003).
add_executable(test_flexible_plate
  test_plate_operator.cpp
  test_plate_statics.cpp
  test_plate_modes.cpp
  test_flexible_plate_plant.cpp
  test_plate_levitation.cpp)
target_link_libraries(test_flexible_plate PRIVATE maglev_flexible_plate maglev_test_alloc
  GTest::gtest_main maglev_warnings)
include(GoogleTest)
gtest_discover_tests(test_flexible_plate DISCOVERY_TIMEOUT 30)
