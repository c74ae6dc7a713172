#pragma once

#include "config/plant_registry.h"
#include "core/ball/ball_plant.h"

namespace maglev::config {

/// Parsed `ball:` block of a rig file (paper 000's single ball).
struct BallPlantParameters final : PlantParameters {
  core::BallParameters ball;
};

/// Registry entry for model "ball".
const PlantType& ball_plant_type();

}  // namespace maglev::config
