# maglev_rigid_plants: rigid-body plants of papers 001 and 002 (plate on four magnets, AMB rotor).
# Pure computation, Eigen only; users include "core/rigid_plants/<file>.h".
add_library(maglev_rigid_plants STATIC
  amb_rotor.cpp
  magnet_plate_plant.cpp)
target_link_libraries(maglev_rigid_plants PUBLIC maglev_core PRIVATE maglev_warnings)
set_target_properties(maglev_rigid_plants PROPERTIES POSITION_INDEPENDENT_CODE ON)
