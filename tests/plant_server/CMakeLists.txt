# test_plant_loop_no_allocation.cpp: every PlantLoop branch and every rig in config/rigs/ under
# LimitMalloc (maglev_test_alloc).
add_executable(test_plant_server test_plant_loop.cpp test_scenario_rig.cpp test_command_provenance.cpp
                                 test_plant_loop_no_allocation.cpp test_plant_loop_injection.cpp)
target_link_libraries(test_plant_server PRIVATE maglev_plant_server maglev_plant_setup maglev_config maglev_flexible_plate maglev_test_alloc GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_plant_server DISCOVERY_TIMEOUT 30 PROPERTIES LABELS plant_server)

# Rig I/O over UDP: frames and device logic in-process, UdpRig against the emulator process.
add_executable(test_rig_io test_rig_frames.cpp test_plant_loop_io.cpp test_rig_device.cpp test_reply_faults.cpp)
target_link_libraries(test_rig_io PRIVATE maglev_plant_server GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_rig_io DISCOVERY_TIMEOUT 30 PROPERTIES LABELS plant_server)
target_sources(test_rig_io PRIVATE test_udp_rig.cpp)
target_link_libraries(test_rig_io PRIVATE maglev_config maglev_rig_device maglev_test_alloc maglev_child_process)
target_compile_definitions(test_rig_io PRIVATE MAGLEV_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_rig_io maglev-rig-emulator)

# Rig file → loop settings, PlantInfo, backend and fallback, as plant_server's main() wires them.
add_executable(test_plant_setup test_plant_setup.cpp)
target_link_libraries(test_plant_setup PRIVATE maglev_plant_setup GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_plant_setup DISCOVERY_TIMEOUT 30 PROPERTIES LABELS plant_server)

# plant_server's own argument checks, run as the user would.
add_test(NAME PlantServerCli.RefusesSchedFifoInLockstep
         COMMAND plant_server --rig ${CMAKE_SOURCE_DIR}/config/rigs/ball.yaml --mode lockstep
                 --sched-fifo)
set_tests_properties(PlantServerCli.RefusesSchedFifoInLockstep PROPERTIES
                     PASS_REGULAR_EXPRESSION "sched-fifo has no use in lockstep mode" LABELS plant_server)
add_test(NAME PlantServerCli.RefusesPeerIsolationOffWithRealRigIo
         COMMAND plant_server --rig ${CMAKE_SOURCE_DIR}/config/rigs/ball.yaml --io udp
                 --device 127.0.0.1:9 --peer-isolation off)
set_tests_properties(PlantServerCli.RefusesPeerIsolationOffWithRealRigIo PROPERTIES
                     PASS_REGULAR_EXPRESSION "--peer-isolation off is for the simulator only" LABELS plant_server)
