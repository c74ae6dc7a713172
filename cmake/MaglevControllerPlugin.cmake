# maglev_add_controller_plugin(NAME SOURCES src... [TYPE type] [NO_INSTALL])
#
# A controller plugin for controller_node (config/controller_plugin.h): a MODULE library named
# maglev_controller_<TYPE>.so (TYPE defaults to NAME), the file name controller_node looks for
# when a controller file says `type: <TYPE>`. Installed into lib/maglev_hil/plugins of the
# install prefix, the directory controller_node searches next to its own bin/; NO_INSTALL (or
# MAGLEV_PLUGIN_INSTALL set to OFF) leaves it out of the install.
#
# This file is shared by the installed SDK (find_package(maglev_hil)) and this repository's own
# build, so plugins built either way come out the same.
include_guard(GLOBAL)

function(maglev_add_controller_plugin name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NO_INSTALL" "TYPE" "SOURCES")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "maglev_add_controller_plugin(${name}): unknown arguments "
                        "${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT arg_SOURCES)
    message(FATAL_ERROR "maglev_add_controller_plugin(${name}): SOURCES is required")
  endif()
  set(type "${name}")
  if(arg_TYPE)
    set(type "${arg_TYPE}")
  endif()
  # The same rule as a controller file's `type:`, so every plugin built here can be named there.
  if(NOT type MATCHES "^[A-Za-z0-9_]+$")
    message(FATAL_ERROR "maglev_add_controller_plugin(${name}): TYPE '${type}' must be letters, "
                        "digits and '_'")
  endif()

  add_library(${name} MODULE ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE maglev_hil::sdk)
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    OUTPUT_NAME "maglev_controller_${type}"
    SUFFIX ".so"
    POSITION_INDEPENDENT_CODE ON
    # Only the entry point is the plugin's interface; hidden symbols cannot collide with the
    # host's copy of core or with another plugin's.
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    # Next to this file, installed or in the source tree.
    set(version_script "${CMAKE_CURRENT_FUNCTION_LIST_DIR}/maglev_controller_plugin.map")
    # The version script exports the entry point alone: hidden visibility does not cover the
    # static libraries a plugin links (maglev_hil::core, ::design, built with default visibility)
    # nor the standard library's template instantiations. --no-undefined: a missing library is a
    # link error here rather than a dlopen() failure on the rig.
    target_link_options(${name} PRIVATE "LINKER:--version-script=${version_script}"
                                        "LINKER:--no-undefined")
    set_property(TARGET ${name} APPEND PROPERTY LINK_DEPENDS ${version_script})
  endif()

  set(install_plugin ON)
  if(arg_NO_INSTALL OR (DEFINED MAGLEV_PLUGIN_INSTALL AND NOT MAGLEV_PLUGIN_INSTALL))
    set(install_plugin OFF)
  endif()
  if(install_plugin)
    # Not CMAKE_INSTALL_LIBDIR: on Debian that is lib/<multiarch> under /usr, and
    # controller_node looks in <its bin>/../lib/maglev_hil/plugins.
    install(TARGETS ${name} LIBRARY DESTINATION lib/maglev_hil/plugins)
  endif()
endfunction()
