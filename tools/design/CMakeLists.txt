# maglev-design: YAML-mode controller design for a rig, and JSON-mode single operations
# (care, place, c2d, hinf) for scripts. The library is separate so tests can reach the parts.
add_library(maglev_design_tool STATIC json_ops.cpp yaml_design.cpp servo_design.cpp hinf_design.cpp
  report_format.cpp)
target_include_directories(maglev_design_tool PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_design_tool PUBLIC maglev_config maglev_design nlohmann_json::nlohmann_json PRIVATE maglev_warnings)
add_executable(maglev-design main.cpp)
target_link_libraries(maglev-design PRIVATE maglev_design_tool maglev_warnings)
