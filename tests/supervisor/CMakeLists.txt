add_executable(test_supervisor
  state_machine_fixture.cpp
  test_state_machine.cpp
  test_trips.cpp
  test_switching.cpp
  test_config.cpp
  test_recorder.cpp
  test_supervisor_node.cpp
  test_idl_bounds.cpp
  test_plant_seq_estimate.cpp
  test_recording_failure.cpp
  test_duplicate_controller.cpp
  test_recorder_link.cpp
  test_roles.cpp
  test_trace_watermark.cpp
  test_names.cpp)
target_link_libraries(test_supervisor PRIVATE maglev_supervisor_process GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_supervisor DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS supervisor)
