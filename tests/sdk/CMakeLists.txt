# The controller SDK (issue 17): the example plugin's law, the installed SDK with the example
# built against it and run in lockstep, and the Debian packages. Label `sdk`.

# The example's law from its own sources, on the rig its YAML names (no install needed).
add_executable(test_sdk_lead_lag test_lead_lag.cpp ${CMAKE_SOURCE_DIR}/examples/my_controller/lead_lag.cpp)
target_link_libraries(test_sdk_lead_lag PRIVATE maglev_config maglev_core maglev_design yaml-cpp
                                                maglev_test_alloc GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_sdk_lead_lag DISCOVERY_TIMEOUT 30 PROPERTIES LABELS sdk)

# `cmake --install` of this build into a scratch prefix, the example configured and built
# against it alone, then the installed programs in lockstep with the plugin (the run's figures
# next to the built-in PD's are printed). Needs every installed program built.
add_executable(test_sdk_install test_sdk_install.cpp ${CMAKE_SOURCE_DIR}/tests/integration/system_fixture.cpp)
target_include_directories(test_sdk_install PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration)
target_link_libraries(test_sdk_install PRIVATE maglev_child_process maglev_transport GTest::gtest_main
                                               maglev_warnings)
target_compile_definitions(test_sdk_install PRIVATE
  MAGLEV_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  MAGLEV_BUILD_DIR="${CMAKE_BINARY_DIR}"
  MAGLEV_CMAKE_COMMAND="${CMAKE_COMMAND}"
  MAGLEV_CXX_COMPILER="${CMAKE_CXX_COMPILER}")
add_dependencies(test_sdk_install ${MAGLEV_PROGRAMS} maglev_core maglev_design)
if(MAGLEV_BUILD_WEB)
  add_dependencies(test_sdk_install dashboard_web)  # installed to share/maglev_hil/web
endif()
gtest_discover_tests(test_sdk_install DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 300 LABELS "sdk;integration" RUN_SERIAL TRUE)

# The .debs: cpack, their Depends, apt's simulated install, unpacked into a scratch root where
# controller_node runs and loads the example built against <root>/usr. Label `package` too, so
# `ctest -LE package` skips the minute it takes.
add_test(NAME Sdk.DebianPackagesInstallAndLoadTheExample
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_packages.sh ${CMAKE_BINARY_DIR} ${CMAKE_COMMAND}
                 ${CMAKE_CPACK_COMMAND})
set_tests_properties(Sdk.DebianPackagesInstallAndLoadTheExample PROPERTIES
                     LABELS "sdk;package" TIMEOUT 400 RUN_SERIAL TRUE)
