# maglev_flexible_plate: paper 003's thin plate (FDM statics, modes, modal plant). Eigen only.
add_library(maglev_flexible_plate STATIC
  plate_grid.cpp
  plate_stiffness.cpp
  plate_statics.cpp
  permanent_magnet.cpp
  plate_modes.cpp
  flexible_plate_plant.cpp)
# Users include "core/flexible_plate/<file>.h": the include root is the repository root.
target_include_directories(maglev_flexible_plate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../..)
target_link_libraries(maglev_flexible_plate PUBLIC maglev_core PRIVATE maglev_warnings)
target_compile_features(maglev_flexible_plate PUBLIC cxx_std_20)
set_target_properties(maglev_flexible_plate PROPERTIES POSITION_INDEPENDENT_CODE ON)
