# The controller SDK as this repository's own build sees it: the same target names the installed
# package exports (maglev_hil::sdk, ::core, ::design; cmake/maglev_hilConfig.cmake.in) and the
# same maglev_add_controller_plugin(), so a plugin's CMakeLists.txt reads the same in both.
# Included before the subdirectories, so that the tests' plugins can use all of it.

# The programs a lab machine runs: installed to bin/ (cmake/install.cmake), the `maglev-hil`
# package; tests that install the SDK depend on them.
set(MAGLEV_PROGRAMS controller_node plant_server supervisor maglev-recorder maglev-gateway
                    maglev-design maglev-experiment maglev-review maglev-mcap-info
                    maglev-rig-emulator maglev-raw-dds-controller)

# What a plugin compiles against: the headers (core/…, config/controller_plugin.h, from the
# include root), the SDK version its entry point reports, and Eigen (core's headers use it).
# Header-only; a plugin that uses the design library or core's laws links maglev_hil::design or
# maglev_hil::core as well.
add_library(maglev_sdk INTERFACE)
target_include_directories(maglev_sdk INTERFACE $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
                                                $<INSTALL_INTERFACE:include/maglev_hil>)
target_compile_definitions(maglev_sdk INTERFACE MAGLEV_HIL_SDK_VERSION="${PROJECT_VERSION}")
target_compile_features(maglev_sdk INTERFACE cxx_std_20)
target_link_libraries(maglev_sdk INTERFACE Eigen3::Eigen)
set_target_properties(maglev_sdk PROPERTIES EXPORT_NAME sdk)
add_library(maglev_hil::sdk ALIAS maglev_sdk)

# Plugins built inside this repository are test fixtures: never installed.
set(MAGLEV_PLUGIN_INSTALL OFF)
include(${CMAKE_CURRENT_LIST_DIR}/MaglevControllerPlugin.cmake)
