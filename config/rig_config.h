#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "config/config_error.h"
#include "config/guard_config.h"
#include "config/plant_registry.h"
#include "core/ball/ball_plant.h"
#include "core/coil_drive.h"
#include "core/plant_model.h"

namespace maglev::config {

/// What the plant's power stage and sensors can take; the plant-local guard enforces it.
struct RigLimits {
  double voltage_min_v = -30.0;  ///< lowest coil voltage the amplifier may apply [V]
  double voltage_max_v = 30.0;   ///< highest coil voltage [V]
  double current_max_a = 3.0;    ///< coil current the guard never lets the voltage exceed [A]
};

/// A rig as loaded from YAML: identity, plant model parameters, limits, guard and channels. It is
/// the single description every process shares (plant_server simulates or drives it, controllers
/// are designed on it, the recorder stores `yaml_text` verbatim), so it is validated completely
/// at load and carries its source for the record. Model-specific parameters live in the block
/// named after the model and are read by that model's PlantType (config/plant_registry.h); the
/// power stage (`actuator:`) is rig configuration shared by all coils, not model code.
struct RigConfig {
  std::filesystem::path path;     ///< the file it came from
  std::string yaml_text;          ///< the file's text as loaded
  std::string name;               ///< rig name, also the DDS partition "rig/<name>" (≤ 31 chars)
  std::string model;              ///< plant model, e.g. "ball"
  double sample_period_s = 1e-4;  ///< Ts, the plant tick [s]
  const PlantType* plant_type = nullptr;         ///< the registry entry of `model`
  std::shared_ptr<const PlantParameters> plant;  ///< the parsed model block
  std::vector<ChannelTravel> travel;             ///< per channel, from the model
  core::CoilDriveParameters actuator;            ///< the power stage (default: voltage)
  core::BallParameters ball;                     ///< copy of the ball block when model == "ball"
  RigLimits limits;
  GuardConfig guard;
  double reference_rate_m_s = 0.004;  ///< default reference ramp rate [m/s] (0: jump)
  std::vector<std::string> channels;  ///< channel names, one per coil/gap (≤ 15 chars each)

  int channel_count() const { return static_cast<int>(travel.size()); }
  /// The model block as its concrete type; ConfigError when the rig is another model.
  template <class Parameters>
  const Parameters& plant_as(std::string_view wanted_model) const {
    const auto* p = dynamic_cast<const Parameters*>(plant.get());
    if (p == nullptr) {
      throw ConfigError(path.string(), 0, "rig.model",
                        "is '" + model + "', this needs a '" + std::string(wanted_model) + "' rig");
    }
    return *p;
  }
};

/// Longest rig name / channel name the wire types carry (PlantInfo string<31>, string<15>).
inline constexpr std::size_t kMaxRigNameLength = 31;
inline constexpr std::size_t kMaxChannelNameLength = 15;
/// PlantInfo.rig_yaml holds at most this many characters of the rig file.
inline constexpr std::size_t kMaxRigYamlLength = 8191;

/// Loads and validates a rig file; throws ConfigError naming file, line and key.
RigConfig load_rig(const std::filesystem::path& path);
/// Same, from text (for tests and tools); `file` is the name used in messages and for resolving
/// relative paths.
RigConfig parse_rig(const std::string& yaml_text, const std::filesystem::path& file);

/// The simulator of the rig's model, in its rest state, driven through the rig's actuator.
std::unique_ptr<core::PlantModel> make_plant(const RigConfig& rig);
/// The rig's linearisation at its operating gaps with the actuator's command as input.
core::LinearModel linearize_rig(const RigConfig& rig);
/// The rig's per-channel SISO design models (PlantType::channel_models), one per channel.
std::vector<core::LinearModel> channel_models_of_rig(const RigConfig& rig);

}  // namespace maglev::config
