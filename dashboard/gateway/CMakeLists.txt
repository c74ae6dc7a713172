# The dashboard gateway's parts that need neither DDS nor a socket: display decimation, the plot
# frame, access control and a client's outbox. The gateway process wires them to transport/ and
# to Boost.Beast (dashboard/README.md).
add_library(maglev_dashboard_gateway STATIC display_decimator.cpp frame_codec.cpp access.cpp
                                            client_outbox.cpp)
target_include_directories(maglev_dashboard_gateway PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_dashboard_gateway PRIVATE maglev_warnings)
