add_executable(test_plant_server test_plant_loop.cpp)
target_link_libraries(test_plant_server PRIVATE maglev_plant_server GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_plant_server DISCOVERY_TIMEOUT 30 PROPERTIES LABELS plant_server)

# Rig I/O over UDP: frames and device logic in-process, UdpRig against the emulator process.
add_executable(test_rig_io test_rig_frames.cpp)
target_link_libraries(test_rig_io PRIVATE maglev_plant_server GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_rig_io DISCOVERY_TIMEOUT 30 PROPERTIES LABELS plant_server)
