#pragma once

#include "config/plant_registry.h"
#include "core/flexible_plate/flexible_plate_plant.h"

namespace maglev::config {

/// Parsed `flexible_plate:` block of a rig file (paper 003's thin plate on five units).
struct FlexiblePlatePlantParameters final : PlantParameters {
  core::flexible_plate::FlexiblePlatePlantParameters plate;
};

/// Registry entry for model "flexible_plate".
const PlantType& flexible_plate_plant_type();

}  // namespace maglev::config
