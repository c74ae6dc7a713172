# Controller plugins for the tests, built as an out-of-tree plugin is: MODULE libraries with
# hidden visibility that include config/controller_plugin.h and core's headers and link nothing of
# the host. Put in build/lib/test_plugins; the tests find them by path (MAGLEV_TEST_PLUGIN_DIR).
set(MAGLEV_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/lib/test_plugins CACHE INTERNAL "")

function(maglev_test_plugin name source)
  add_library(${name} MODULE ${source})
  set_target_properties(${name} PROPERTIES PREFIX "" OUTPUT_NAME maglev_controller_${name}
                        LIBRARY_OUTPUT_DIRECTORY ${MAGLEV_TEST_PLUGIN_DIR}
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE MAGLEV_HIL_SDK_VERSION="${PROJECT_VERSION}")
  target_link_libraries(${name} PRIVATE Eigen3::Eigen maglev_warnings)
endfunction()

maglev_test_plugin(test_pd test_pd_plugin.cpp)
set(bad_kinds other_abi factory_throws factory_crashes not_a_plugin builtin_name)
set(kind 1)
foreach(bad ${bad_kinds})
  maglev_test_plugin(${bad} bad_plugins.cpp)
  target_compile_definitions(${bad} PRIVATE BAD_PLUGIN_KIND=${kind})
  math(EXPR kind "${kind} + 1")
endforeach()
add_custom_target(maglev_test_plugins DEPENDS test_pd ${bad_kinds})
