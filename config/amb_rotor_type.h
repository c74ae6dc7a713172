#pragma once

#include "config/plant_registry.h"
#include "core/rigid_plants/amb_rotor.h"

namespace maglev::config {

/// Parsed `amb_rotor:` block of a rig file: paper 002's linearised active magnetic bearing with
/// one (Fig. 1) or two (Fig. 2) radial channels.
struct AmbRotorPlantParameters final : PlantParameters {
  core::AmbRotorParameters rotor;
};

/// Registry entry for model "amb_rotor". Its linearisation is in gap coordinates like the other
/// models: per axis the state is [gap, d(gap)/dt] (positions first, then velocities, then the coil
/// currents for the coil model), x_op = [nominal gap, 0, 0], output the gaps; gap = nominal − x
/// of the paper's displacement x, so the position rows are those of
/// AmbRotorPlant::linearize_command_input() with x and ẋ negated.
const PlantType& amb_rotor_plant_type();

}  // namespace maglev::config
