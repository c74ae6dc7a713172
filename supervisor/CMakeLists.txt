# supervisor/: the safety state machine, trips, switch orchestration and the MCAP
# recorder (library maglev_supervisor, testable without DDS), and the `supervisor`
# process that wires them to the rig's topics.
add_library(maglev_supervisor STATIC
  names.cpp
  config.cpp
  controller_liveness.cpp
  roles.cpp
  state_machine.cpp
  recorder.cpp
  recorder_link.cpp
)
target_include_directories(maglev_supervisor PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_supervisor
  PUBLIC maglev_transport maglev_mcap maglev_config yaml-cpp spdlog::spdlog
  PRIVATE maglev_warnings)

# The DDS side of the process (node wiring and the ctl client), separate so the
# end-to-end test can run a node in-process.
add_library(maglev_supervisor_process STATIC supervisor_node.cpp supervisor_client.cpp supervisor_ctl.cpp
                                             recorder_node.cpp)
target_link_libraries(maglev_supervisor_process PUBLIC maglev_supervisor PRIVATE maglev_warnings)

add_executable(supervisor main.cpp)
target_link_libraries(supervisor PRIVATE maglev_supervisor_process maglev_warnings)
target_compile_definitions(supervisor PRIVATE MAGLEV_VERSION="${PROJECT_VERSION}+git.${MAGLEV_GIT_DESCRIBE}")

# The recorder as a process of its own (`recorder: process`): a supervisor crash is recorded.
add_executable(maglev-recorder recorder_main.cpp)
target_link_libraries(maglev-recorder PRIVATE maglev_supervisor_process maglev_warnings)
target_compile_definitions(maglev-recorder PRIVATE MAGLEV_VERSION="${PROJECT_VERSION}+git.${MAGLEV_GIT_DESCRIBE}")
