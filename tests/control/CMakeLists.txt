# Tests of maglev_control: paper 002's compensator designs and their closed loops on the AMB rotor.
add_executable(test_control
  test_amb_design.cpp
  test_amb_regulation.cpp
  test_amb_no_allocation.cpp)
target_link_libraries(test_control PRIVATE maglev_control maglev_test_alloc GTest::gtest_main
  maglev_warnings)
target_include_directories(test_control PRIVATE ${CMAKE_SOURCE_DIR})
include(GoogleTest)
gtest_discover_tests(test_control DISCOVERY_TIMEOUT 30)

# The `amb_rotor:` rig block and registry entry (config/amb_rotor_type) and the controller types
# of papers 001 and 002 loaded from config/controllers/ (config/amb_controllers,
# config/hinf_dia_controller), apart so that the compensator tests do not depend on the YAML
# layer. Built once maglev_config lists the entry.
if(TARGET maglev_config)
  get_target_property(maglev_config_sources maglev_config SOURCES)
  if("amb_rotor_type.cpp" IN_LIST maglev_config_sources)
    add_executable(test_control_config test_amb_config.cpp test_amb_controller_types.cpp
      test_hinf_dia_controller_type.cpp)
    target_link_libraries(test_control_config PRIVATE maglev_config maglev_test_alloc
      GTest::gtest_main maglev_warnings)
    target_compile_definitions(test_control_config PRIVATE MAGLEV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    gtest_discover_tests(test_control_config DISCOVERY_TIMEOUT 30)
  endif()
endif()
