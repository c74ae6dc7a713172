#pragma once

#include "config/plant_registry.h"
#include "core/rigid_plants/magnet_plate_plant.h"

namespace maglev::config {

/// Parsed `magnet_plate:` block of a rig file (paper 001's rigid steel plate on four magnets).
struct MagnetPlatePlantParameters final : PlantParameters {
  core::MagnetPlateParameters plate;
};

/// Registry entry for model "magnet_plate". The block may start with `preset: plate1|plate2`
/// (Table 2's two plates with Table 3's magnets); every key then becomes optional and overrides
/// the preset. Without a preset every key is required.
const PlantType& magnet_plate_plant_type();

}  // namespace maglev::config
