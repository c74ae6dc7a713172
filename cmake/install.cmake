# Every install rule of the project, in one place (cmake/README.md has the layout). Included at
# the end of the top-level CMakeLists.txt, when every target exists. Two components, the two
# Debian packages of cmake/package.cmake: `runtime` (what a rig PC runs) and `dev` (what a
# plugin is built against).

include(CMakePackageConfigHelpers)

set(MAGLEV_INSTALL_CMAKEDIR lib/cmake/maglev_hil)
set(MAGLEV_INSTALL_DATADIR share/maglev_hil)

# cpack (tests/sdk/test_packages.sh) and `cmake --install` only copy what `make` built; without
# this, cpack's preinstall step would build every test and benchmark first.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

# --- runtime -------------------------------------------------------------------------------------

install(TARGETS ${MAGLEV_PROGRAMS} RUNTIME DESTINATION bin COMPONENT runtime)

# The processes find these next to their bin/ (transport/participant.cpp: profiles_dir()).
install(DIRECTORY ${CMAKE_SOURCE_DIR}/deploy/profiles/ DESTINATION ${MAGLEV_INSTALL_DATADIR}/profiles
        COMPONENT runtime FILES_MATCHING PATTERN "*.xml")
# Same relative layout as the source tree: the files name each other by relative paths.
foreach(dir rigs controllers supervisor)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/config/${dir} DESTINATION ${MAGLEV_INSTALL_DATADIR}/config
          COMPONENT runtime FILES_MATCHING PATTERN "*.yaml")
endforeach()
install(DIRECTORY ${CMAKE_SOURCE_DIR}/experiments/ DESTINATION ${MAGLEV_INSTALL_DATADIR}/experiments
        COMPONENT runtime FILES_MATCHING PATTERN "*.yaml" PATTERN "*.md")
install(DIRECTORY ${CMAKE_SOURCE_DIR}/tools/review/foxglove/
        DESTINATION ${MAGLEV_INSTALL_DATADIR}/foxglove COMPONENT runtime)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/deploy/shm-clean.sh
        DESTINATION ${MAGLEV_INSTALL_DATADIR}/deploy COMPONENT runtime)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/deploy/security/make-lab-pki.sh
        DESTINATION ${MAGLEV_INSTALL_DATADIR}/deploy/security COMPONENT runtime)
install(FILES ${CMAKE_SOURCE_DIR}/deploy/security/README.md
        DESTINATION ${MAGLEV_INSTALL_DATADIR}/deploy/security COMPONENT runtime)
if(MAGLEV_BUILD_WEB)
  # maglev-gateway --web-root <prefix>/share/maglev_hil/web
  install(DIRECTORY ${MAGLEV_WEB_ROOT}/ DESTINATION ${MAGLEV_INSTALL_DATADIR}/web
          COMPONENT runtime)
endif()

# --- dev: the controller SDK ---------------------------------------------------------------------

# The headers of the libraries a plugin may link (core, core/ball, core/design: they include only
# each other and Eigen) and the plugin ABI, under their repository paths.
foreach(dir core core/ball core/design)
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.h)
  install(FILES ${headers} DESTINATION include/maglev_hil/${dir} COMPONENT dev)
endforeach()
install(FILES ${CMAKE_SOURCE_DIR}/config/controller_plugin.h
        DESTINATION include/maglev_hil/config COMPONENT dev)

set_target_properties(maglev_core PROPERTIES EXPORT_NAME core)
set_target_properties(maglev_design PROPERTIES EXPORT_NAME design)
# Their include directory is in each target's INSTALL_INTERFACE (cmake/sdk.cmake, core/).
install(TARGETS maglev_sdk maglev_core maglev_design EXPORT maglev_hilTargets
        ARCHIVE DESTINATION lib COMPONENT dev)
install(EXPORT maglev_hilTargets NAMESPACE maglev_hil:: DESTINATION ${MAGLEV_INSTALL_CMAKEDIR}
        COMPONENT dev)
# A stripped install (`cmake --install --strip`, the .debs) strips the programs only; the
# archives' debug information (RelWithDebInfo: ~200 MB each) would be most of maglev-hil-dev.
install(CODE "
  if(CMAKE_INSTALL_DO_STRIP)
    foreach(archive libmaglev_core.a libmaglev_design.a)
      execute_process(COMMAND \"${CMAKE_STRIP}\" --strip-debug
                              \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/\${archive}\"
                      COMMAND_ERROR_IS_FATAL ANY)
    endforeach()
  endif()" COMPONENT dev)

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/maglev_hilConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/cmake/maglev_hilConfig.cmake
                              INSTALL_DESTINATION ${MAGLEV_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the plugin ABI (the host checks kControllerPluginAbiVersion at
# load as well; this refuses the mismatch when the plugin is configured).
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/maglev_hilConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/maglev_hilConfig.cmake
              ${CMAKE_BINARY_DIR}/cmake/maglev_hilConfigVersion.cmake
              ${CMAKE_CURRENT_LIST_DIR}/MaglevControllerPlugin.cmake
              ${CMAKE_CURRENT_LIST_DIR}/maglev_controller_plugin.map
        DESTINATION ${MAGLEV_INSTALL_CMAKEDIR} COMPONENT dev)

# The out-of-tree plugin example, where its YAML's relative rig path (../../config/rigs) lands on
# the installed configs.
install(DIRECTORY ${CMAKE_SOURCE_DIR}/examples/my_controller
        DESTINATION ${MAGLEV_INSTALL_DATADIR}/examples COMPONENT dev
        PATTERN "build*" EXCLUDE)
