# controller_node: hosts one controller from core on a rig's DDS partition.
# maglev_controller_node is the host logic (no DDS participant: unit-testable); the
# executable adds the DDS wiring, the trace and status threads, and main.cpp.
add_library(maglev_controller_node STATIC controller_host.cpp command_trace.cpp status_report.cpp
                                   id_claim.cpp loop_channel_answerer.cpp isolated_load.cpp)
target_include_directories(maglev_controller_node PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_controller_node PUBLIC maglev_core maglev_transport spdlog::spdlog
                                             PRIVATE maglev_warnings)

add_executable(controller_node main.cpp publishers.cpp)
# maglev_alloc_check's hooks replace the allocator in this executable (--check-allocations); a
# plugin loaded with dlopen allocates through them too.
target_link_libraries(controller_node PRIVATE maglev_controller_node maglev_config maglev_alloc_check
                                              spdlog::spdlog maglev_warnings)
