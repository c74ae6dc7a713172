# maglev-raw-dds-controller: a controller written only from idl/PROTOCOL.md on Fast DDS's public
# API. It links the generated wire types and nothing else of the project (no transport/,
# config/ or core/), so that building it proves the document and the IDL are enough.
add_executable(maglev-raw-dds-controller main.cpp dds_controller.cpp dds_qos.cpp answerer.cpp
                                         ball_pd_law.cpp match_log.cpp)
target_link_libraries(maglev-raw-dds-controller PRIVATE maglev_idl fastrtps fastcdr
                                                        Threads::Threads maglev_warnings)

# The law alone (no DDS): the rig's numbers, the equilibrium, the bumpless takeover.
include(GoogleTest)
add_executable(test_raw_dds_law test_ball_pd_law.cpp ball_pd_law.cpp)
target_link_libraries(test_raw_dds_law PRIVATE GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_raw_dds_law DISCOVERY_TIMEOUT 30)
