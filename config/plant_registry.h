#pragma once

#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "config/yaml_map.h"
#include "core/coil_drive.h"
#include "core/linear_model.h"
#include "core/plant_model.h"

namespace maglev::config {

/// Where the body can be at one channel: the guard lands towards support_gap_m, PlantInfo reports
/// the range, references are checked against it [m].
struct ChannelTravel {
  double operating_gap_m = 0.0;    ///< design operating gap
  double support_gap_m = 0.0;      ///< where the body rests when not levitated (> operating)
  double magnet_face_gap_m = 0.0;  ///< mechanical stop at the magnet face (< operating)
};

/// The model-specific block of a rig file, parsed by its PlantType. A base class so that a new
/// model is one registry entry and one struct; users get the concrete type with
/// RigConfig::plant_as<T>().
struct PlantParameters {
  virtual ~PlantParameters() = default;
};

/// One plant model a rig's `rig.model:` can name: how to read its block (the YAML mapping named
/// after the model), how many channels it has and where they can move, its linearisation for
/// design, and how to build its simulator. The registry (plant_registry.cpp) is a plain table of
/// these, so plant_server, the rig emulator, controller designs and tools all learn a new model
/// from one entry.
struct PlantType {
  std::string_view name;     ///< value of rig.model, also the model block's key
  std::string_view summary;  ///< one line for --help and error messages
  /// Reads every key of the model block (the caller calls finish()); throws ConfigError.
  std::shared_ptr<const PlantParameters> (*parse)(YamlMap& block);
  /// One entry per channel, in channel order.
  std::vector<ChannelTravel> (*travel)(const PlantParameters& parameters);
  /// Linearisation at the operating gaps with the rig's power stage: input the per-channel
  /// commands [V] (terminal voltage or amplifier input, by drive kind), output the gaps [m];
  /// x_op/u_op give the operating point (u_op is the command that holds the body there).
  core::LinearModel (*linearize)(const PlantParameters& parameters,
                                 const core::CoilDriveParameters& drive);
  /// The simulator, in its rest state, driven through `drive`.
  std::unique_ptr<core::PlantModel> (*build)(const PlantParameters& parameters,
                                             const core::CoilDriveParameters& drive);
  /// What a decentralised design takes as each channel (maglev-design on multi-channel rigs):
  /// one single-input single-output model per channel, in channel order, input that channel's
  /// command [V], output its gap [m], x_op/u_op of that channel. The coupling between channels is
  /// left out by each model's own documented approximation; a design is judged on `linearize`'s
  /// coupled model.
  std::vector<core::LinearModel> (*channel_models)(const PlantParameters& parameters,
                                                   const core::CoilDriveParameters& drive);
};

/// All registered plant models.
std::span<const PlantType> plant_types();
/// The model named `name`, or nullptr.
const PlantType* find_plant_type(std::string_view name);

}  // namespace maglev::config
