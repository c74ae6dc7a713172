# maglev_design: LTI tools (state space, c2d, frequency response), Riccati, pole placement, servo
# design, margins. Eigen only.
add_library(maglev_design STATIC
  c2d.cpp
  care.cpp
  checks.cpp
  expm.cpp
  hinf.cpp
  lti.cpp
  margins.cpp
  observer_servo.cpp
  place.cpp
  riccati_kernels.cpp
  sampled_loop.cpp
  servo.cpp)
# Users include "core/design/<file>.h", so the include root is the repository root. Of the rest of
# core it needs only the header core/linear_model.h, so it links Eigen alone: maglev_core (whose
# servo and PD designs place poles with it) links maglev_design, never the other way round.
target_include_directories(maglev_design PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/../..>
                                                $<INSTALL_INTERFACE:include/maglev_hil>)
target_link_libraries(maglev_design PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:maglev_warnings>)
target_compile_features(maglev_design PUBLIC cxx_std_20)
set_target_properties(maglev_design PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(maglev_hil::design ALIAS maglev_design)
