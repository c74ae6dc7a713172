#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/ball_plant.h"
#include "core/plant_model.h"

namespace maglev::config {

/// What the plant's power stage and sensors can take; the plant-local guard enforces it.
struct RigLimits {
  double voltage_min_v = -30.0;  ///< lowest coil voltage the amplifier may apply [V]
  double voltage_max_v = 30.0;   ///< highest coil voltage [V]
  double current_max_a = 3.0;    ///< coil current the guard never lets the voltage exceed [A]
};

/// The plant-local guard of DESIGN.md "Safety": command deadline, heartbeats and the landing.
struct GuardConfig {
  int hold_ticks = 50;  ///< consecutive deadline misses before the guard takes over
  double supervisor_timeout_s =
      1.0;  ///< levitating without a supervisor heartbeat this long → land
  double lockstep_timeout_s = 0.05;  ///< lockstep: wall-clock wait for commands per tick [s]
  double landing_rate_m_s = 0.005;   ///< reference ramp towards the support while landing [m/s]
  double landed_tolerance_m = 2e-5;  ///< within this of the support counts as landed [m]
  /// Safety controller run inside the plant; resolved against the rig file's directory.
  std::filesystem::path fallback_controller;
};

/// A rig as loaded from YAML: identity, plant model parameters, limits, guard and channels. It is
/// the single description every process shares (plant_server simulates or drives it, controllers
/// are designed on it, the recorder stores `yaml_text` verbatim), so it is validated completely
/// at load and carries its source for the record. Model-specific parameters live in the block
/// named after the model; only `ball` exists so far (its block is `ball`).
struct RigConfig {
  std::filesystem::path path;     ///< the file it came from
  std::string yaml_text;          ///< the file's text as loaded
  std::string name;               ///< rig name, also the DDS partition "rig/<name>" (≤ 31 chars)
  std::string model;              ///< plant model, e.g. "ball"
  double sample_period_s = 1e-4;  ///< Ts, the plant tick [s]
  core::BallParameters ball;      ///< valid when model == "ball"
  RigLimits limits;
  GuardConfig guard;
  double reference_rate_m_s = 0.004;  ///< default reference ramp rate [m/s] (0: jump)
  std::vector<std::string> channels;  ///< channel names, one per coil/gap (≤ 15 chars each)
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

/// The simulator of the rig's model, in its rest state.
std::unique_ptr<core::PlantModel> make_plant(const RigConfig& rig);

}  // namespace maglev::config
