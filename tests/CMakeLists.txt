# GoogleTest suites, one executable per layer; `make test` runs them all through ctest.
include(GoogleTest)
# The allocation guard every no-allocation test links (tests/common/limit_malloc.h).
add_subdirectory(common)
# Controller plugins the config and controller_node tests load (tests/plugins/README.md).
add_subdirectory(plugins)
foreach(suite core design flexible_plate rigid_plants control mcap config transport plant_server controller_node supervisor tools experiment dashboard deploy integration sdk fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt)
    add_subdirectory(${suite})
  endif()
endforeach()
# Paper 003's layout objective and GA (core/layout, issue 16).
add_subdirectory(layout)
