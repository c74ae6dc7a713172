# tools/process: child processes (fork/exec, logs, bounded waits) for the experiment runner and
# the multi-process tests.
add_library(maglev_child_process STATIC child_process.cpp)
target_include_directories(maglev_child_process PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_child_process PRIVATE maglev_warnings)
