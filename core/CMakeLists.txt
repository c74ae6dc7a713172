# maglev_core: plant models, controllers and synthesis. Pure computation: Eigen only. The ball of
# paper 000 (ball/) is compiled in here: every process and most tests use it.
add_library(maglev_core STATIC
  ball/ball_designs.cpp
  ball/ball_plant.cpp
  disturbance.cpp
  injection.cpp
  ball/pd_controller.cpp
  current_command_controller.cpp
  pid_controller.cpp
  servo_state_feedback.cpp
  state_space_controller.cpp)
# Users include "core/<file>.h", so the include root is the repository root; installed, it is
# include/maglev_hil (cmake/install.cmake).
target_include_directories(maglev_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>
                                              $<INSTALL_INTERFACE:include/maglev_hil>)
# The designs here (servo, PD) place poles with design::place; maglev_design needs only core's
# header linear_model.h, so there is no cycle.
# The warning flags are this build's, not an installed user's: BUILD_INTERFACE keeps them out of
# the exported link interface of the static library.
target_link_libraries(maglev_core PUBLIC maglev_design Eigen3::Eigen
                                  PRIVATE $<BUILD_INTERFACE:maglev_warnings>)
target_compile_features(maglev_core PUBLIC cxx_std_20)
# PIC: controller plugins (shared objects) link it.
set_target_properties(maglev_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(maglev_hil::core ALIAS maglev_core)

# Sub-libraries of core (each pure computation, Eigen only), one directory per concept:
# design/ (LTI tools, Riccati, margins), flexible_plate/ (paper 003), rigid_plants/ (papers
# 001 and 002). Each links maglev_core and is linked by whoever needs it.
foreach(sub design flexible_plate layout rigid_plants control)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
