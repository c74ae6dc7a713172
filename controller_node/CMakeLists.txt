# controller_node: hosts one controller from core on a rig's DDS partition.
# maglev_controller_node is the host logic (no DDS participant: unit-testable); the
# executable (main.cpp) adds the DDS wiring.
add_library(maglev_controller_node STATIC controller_host.cpp command_trace.cpp status_report.cpp)
target_include_directories(maglev_controller_node PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_controller_node PUBLIC maglev_core maglev_transport
                                             PRIVATE maglev_warnings)
