# The dashboard gateway. Its parts that need neither DDS nor a socket (display decimation, the
# plot frame, access control, a client's outbox, the live feed, the rig set) are a library of
# their own, tested without either; the process adds the DDS side (gateway_node, through
# transport/) and the Boost.Beast server (dashboard/README.md).
add_library(maglev_dashboard_gateway STATIC display_decimator.cpp frame_codec.cpp access.cpp
                                            client_outbox.cpp live_feed.cpp rig_set.cpp)
target_include_directories(maglev_dashboard_gateway PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_dashboard_gateway PRIVATE nlohmann_json::nlohmann_json maglev_warnings)

# The recordings directory served for review (recording_library): no DDS and no socket either,
# but the review tool's reader and compare, so a library of its own that the pure one does not
# drag into its tests.
add_library(maglev_recording_library STATIC recording_library.cpp)
target_link_libraries(maglev_recording_library
  PUBLIC maglev_dashboard_gateway maglev_review
  PRIVATE maglev_supervisor nlohmann_json::nlohmann_json maglev_warnings)

# TLS for lab networks (--tls-cert): Boost.Asio's SSL over Debian's OpenSSL (libssl-dev).
find_package(OpenSSL REQUIRED)
add_library(maglev_gateway_process STATIC gateway_node.cpp web_server.cpp rig_feeds.cpp)
target_link_libraries(maglev_gateway_process
  PUBLIC maglev_dashboard_gateway maglev_recording_library maglev_transport maglev_supervisor
         Boost::boost
  PRIVATE OpenSSL::SSL OpenSSL::Crypto nlohmann_json::nlohmann_json maglev_warnings)
add_executable(maglev-gateway main.cpp)
target_link_libraries(maglev-gateway PRIVATE maglev_gateway_process spdlog::spdlog
                                             maglev_warnings)
