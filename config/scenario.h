// Scenario files: the disturbances, sensor imperfections and actuator limits of one simulated
// experiment, read strictly (file:line: key errors) into core's DisturbanceProgram, SensorModel
// and ActuatorSaturation.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/disturbance.h"
#include "core/injection.h"

namespace maglev::config {

/// One scenario as loaded: what to push the plant with, how its sensors lie and where the power
/// stage clips. The file's text is kept so a recording can carry the exact scenario it ran.
/// Channel indices and noise bands were validated against the rig the scenario was loaded for
/// (its channel count and sample period), so make_program() for that rig cannot fail.
///
/// Schema (SI units in the key names; optional keys in brackets):
///
///     scenario: {name: NAME, [description: TEXT]}
///     disturbances:                       # a list, may be empty: []
///       - {kind: step, channel: C, amplitude_n: F, at_s: T, [until_s: T]}
///       - {kind: sine, channel: C, amplitude_n: F, frequency_hz: F, phase_rad: P,
///          [start_s: T], [stop_s: T]}
///       - {kind: unbalance, channels: [CX, CY], mass_eccentricity_kg_m: ME, speed_rad_s: W,
///          phase_rad: P, [start_s: T]}
///       - {kind: white_noise, channel: C, rms_n: F | psd_n2_per_hz: S, band_hz: [LO, HI],
///          [filter_order: 4], seed: N, [start_s: T], [stop_s: T]}
///     [sensors:                           # absent: ideal sensors
///       seed: N
///       [gap: {[noise_m: S], [offset_m: O], [adc_bits: B, full_scale_m: [MIN, MAX]]}]
///       [current: {[noise_a: S], [offset_a: O], [adc_bits: B, full_scale_a: [MIN, MAX]]}]]
///     [actuator: {saturation_v: [MIN, MAX]}]   # absent: no extra clamp
///     [injection:                         # a test voltage at the controller output (ISO 14839-3)
///       {kind: multisine, channel: C, amplitude_v: A, period_s: T,
///        band_hz: [LO, HI], [lines_per_decade: N]  |  frequencies_hz: [F1, F2, ...],
///        [start_s: T], [stop_s: T]}]
///     [rotor_speed:                       # amb_rotor rigs, simulated: the rotor's speed over
///       - {at_s: T, speed_rad_s: W, [ramp_s: R]}   # plant time (absent: the rig's, constant)
///
/// The injection adds d_k (core/injection.h: every line of amplitude A, Schroeder phases, period
/// T a whole number of samples, lines at harmonics of 1/T) to the active controller's command
/// while the plant levitates under it; where exactly is in plant_server/plant_loop.h. band_hz
/// takes every harmonic in the band (or about N per decade); frequencies_hz must each be a
/// harmonic of 1/T. It is a voltage, so unlike the forces it runs on real rig I/O too.
struct Scenario {
  std::filesystem::path path;
  std::string yaml_text;
  std::string name;
  std::string description;
  int channel_count = 0;         ///< of the rig it was validated for
  double sample_period_s = 0.0;  ///< of the rig it was validated for
  std::vector<core::DisturbanceSpec> disturbances;
  std::uint64_t sensor_seed = 0;
  core::MeasurementModel gap_sensor{};
  core::MeasurementModel current_sensor{};
  core::ActuatorSaturation actuator{};
  std::optional<core::MultisineInjection> injection;
  std::vector<core::RotorSpeedChange> rotor_speed;  ///< empty: the rig's speed throughout
  int rotor_speed_line = 0;                         ///< of the rotor_speed key, for messages

  core::DisturbanceProgram make_program() const {
    return core::DisturbanceProgram(channel_count, sample_period_s, disturbances);
  }
  /// The injection's signal (empty without one).
  core::Multisine make_injection() const {
    return injection ? core::Multisine(*injection, sample_period_s) : core::Multisine();
  }
  core::SensorModel make_sensors() const {
    return core::SensorModel(gap_sensor, current_sensor, sensor_seed);
  }
};

/// Parses scenario text for a rig with `channel_count` channels ticking at sample_period_s.
/// Throws ConfigError naming file, line and key (e.g. "disturbances[1].channel").
Scenario parse_scenario(const std::string& yaml_text, const std::filesystem::path& file,
                        int channel_count, double sample_period_s);
/// Reads and parses a scenario file.
Scenario load_scenario(const std::filesystem::path& path, int channel_count,
                       double sample_period_s);

}  // namespace maglev::config
