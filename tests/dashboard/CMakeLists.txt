add_executable(test_dashboard test_display_decimator.cpp test_frame_codec.cpp test_access.cpp
                              test_client_outbox.cpp test_live_feed.cpp test_rig_set.cpp)
target_link_libraries(test_dashboard PRIVATE maglev_dashboard_gateway nlohmann_json::nlohmann_json GTest::gtest_main
                                             maglev_warnings)
target_compile_definitions(test_dashboard PRIVATE MAGLEV_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}"
                                                 MAGLEV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(test_dashboard DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS dashboard)

# The recordings served for review, against real MCAP files the supervisor's Recorder writes.
add_executable(test_dashboard_recordings test_recording_library.cpp)
target_link_libraries(test_dashboard_recordings PRIVATE maglev_recording_library maglev_supervisor
                                                        nlohmann_json::nlohmann_json
                                                        GTest::gtest_main maglev_warnings)
target_compile_definitions(test_dashboard_recordings PRIVATE MAGLEV_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
gtest_discover_tests(test_dashboard_recordings DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120
                     LABELS dashboard)

# The browser app's unit tests (vitest: the frame decoder on the C++ encoder's fixture, the live
# buffer, the request tracker).
if(MAGLEV_BUILD_WEB)
  add_test(NAME dashboard_web_unit COMMAND ${MAGLEV_NPM} test --silent
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/dashboard/web)
  set_tests_properties(dashboard_web_unit PROPERTIES TIMEOUT 120 LABELS "dashboard;web")
endif()

# The web server over TLS (--tls-cert): a certificate made with the openssl tool at test time.
add_executable(test_dashboard_tls test_web_tls.cpp)
target_link_libraries(test_dashboard_tls PRIVATE maglev_gateway_process OpenSSL::SSL OpenSSL::Crypto
                                                 nlohmann_json::nlohmann_json GTest::gtest_main
                                                 maglev_warnings)
target_compile_definitions(test_dashboard_tls PRIVATE MAGLEV_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
gtest_discover_tests(test_dashboard_tls DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS dashboard)
