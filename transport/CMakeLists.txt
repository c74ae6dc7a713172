# transport/: the only code that touches Fast DDS, plus loop timing helpers and the
# MCAP recording format (mcap/).
add_library(maglev_transport STATIC participant.cpp loop_clock.cpp thread_guard.cpp loop_channel.cpp
                                   identity.cpp)
target_include_directories(maglev_transport PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_transport PUBLIC maglev_idl fastrtps fastcdr Threads::Threads
                                       PRIVATE maglev_warnings)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mcap/CMakeLists.txt)
  add_subdirectory(mcap)
endif()
