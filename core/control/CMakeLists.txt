# maglev_control: paper 002's compensators (zero-power, integral, unbalance) by constrained pole
# placement, their realisation and discretisation, and the runtime law hosting them. Eigen only.
add_library(maglev_control STATIC
  amb_compensators.cpp
  compensator_controller.cpp
  polynomial.cpp)
target_link_libraries(maglev_control PUBLIC maglev_core maglev_design maglev_rigid_plants
  PRIVATE maglev_warnings)
set_target_properties(maglev_control PROPERTIES POSITION_INDEPENDENT_CODE ON)
