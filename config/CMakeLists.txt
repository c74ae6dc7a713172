# maglev_config: YAML rig and controller files → core's parameter structs, validated with
# messages that name file, line and key. Shared by plant_server, controller_node and tools;
# no DDS here, and core stays Eigen-only.
add_library(maglev_config STATIC
  yaml_map.cpp
  rig_config.cpp
  scenario.cpp
  plant_registry.cpp
  ball_plant_type.cpp
  flexible_plate_type.cpp
  magnet_plate_type.cpp
  amb_rotor_type.cpp
  controller_config.cpp
  controller_registry.cpp
  ball_controllers.cpp
  linear_controllers.cpp
  amb_controllers.cpp
  hinf_dia_controller.cpp
  plugin_library.cpp)
target_include_directories(maglev_config PUBLIC ${CMAKE_SOURCE_DIR})
include(GNUInstallDirs)
# Where `type: NAME` finds maglev_controller_NAME.so once installed (plugin_library.h).
target_compile_definitions(maglev_config PRIVATE
  MAGLEV_PLUGIN_INSTALL_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/maglev_hil/plugins")
target_compile_definitions(maglev_config PUBLIC MAGLEV_HIL_SDK_VERSION="${PROJECT_VERSION}")
target_link_libraries(maglev_config PUBLIC ${CMAKE_DL_LIBS} maglev_core maglev_control maglev_design maglev_flexible_plate maglev_rigid_plants yaml-cpp PRIVATE maglev_warnings)
