# CPack: two Debian packages from the install components of cmake/install.cmake, for /usr.
#   maglev-hil       runtime: the binaries, Fast DDS profiles, rig/controller/supervisor configs
#   maglev-hil-dev   SDK: headers, static libraries, the CMake package, the plugin example
# `make package` (top-level Makefile) builds them; tests/sdk/test_packages.sh checks they install.

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME maglev-hil)
set(CPACK_PACKAGE_VENDOR "maglev-hil")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "Maglevhil maintainers <maintainers@users.noreply.maglevhil.example>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# The build is RelWithDebInfo: unstripped, the binaries are ~200 MB each.
set(CPACK_STRIP_FILES ON)

set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # <name>_<version>-<release>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_PACKAGE_SECTION science)

set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME maglev-hil)
# One string each (a list's ";" would reach the control file): the synopsis line, then the
# extended text (CPACK_PACKAGE_DESCRIPTION_SUMMARY unset, so CPack keeps this first line).
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION "magnetic-levitation hardware-in-the-loop control over Fast DDS
plant_server (simulator or real rig I/O), controller_node, supervisor and recorder, the
dashboard gateway and the design, review and experiment tools, with the Fast DDS profiles and
the rig, controller, supervisor and experiment files in /usr/share/maglev_hil.")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME maglev-hil-dev)
set(CPACK_DEBIAN_DEV_DESCRIPTION "controller SDK of maglev-hil: build plugins for controller_node
Headers, static libraries and the CMake package (find_package(maglev_hil),
maglev_add_controller_plugin) to build controller plugins that controller_node loads, and an
example plugin in /usr/share/maglev_hil/examples/my_controller.")
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)

# Depends of the runtime package from the libraries the binaries link (dpkg-shlibdeps), so they
# follow the Debian release the package was built on. Without dpkg-shlibdeps, Debian 12's names.
find_program(MAGLEV_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(MAGLEV_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
else()
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS
      "libfastrtps2.9, libfastcdr1, libyaml-cpp0.7, libspdlog1.10, libfmt9, libzstd1, libssl3, libstdc++6, libgcc-s1, libc6")
endif()
# The SDK: its headers include Eigen's, plugins are loaded by the runtime's controller_node of
# the same version (the ABI check at load would refuse another one).
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "maglev-hil (= ${PROJECT_VERSION}-${CPACK_DEBIAN_PACKAGE_RELEASE}), libeigen3-dev (>= 3.4), cmake (>= 3.25), g++")

include(CPack)
