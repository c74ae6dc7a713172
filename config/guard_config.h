// The plant-local guard's parameters, declared once: the rig file sets every one of them
// (config::load_rig) and plant_server's loop and node read them from here.
#pragma once

#include <filesystem>

namespace maglev::config {

/// The plant-local guard of DESIGN.md "Safety": command deadline, heartbeats and the landing.
/// The defaults are those of the shipped rigs; a rig file must still give each key (strict
/// reader), so they matter only to code that builds a guard by hand (tests, tools).
struct GuardConfig {
  int hold_ticks = 50;  ///< consecutive deadline misses before the guard takes over [ticks]
  double supervisor_timeout_s =
      1.0;  ///< levitating without a supervisor heartbeat this long → land [s]
  double lockstep_timeout_s = 0.05;   ///< lockstep/paced: wall-clock wait for a tick's commands [s]
  double landing_rate_m_s = 0.005;    ///< reference ramp towards the support while landing [m/s]
  double landed_tolerance_m = 2e-5;   ///< within this of the support counts as landed [m]
  double landing_overshoot_m = 2e-4;  ///< landing target beyond the support, so the body is pressed
                                      ///< onto it rather than hovering just above [m]
  int landed_confirm_ticks = 100;     ///< ticks resting on the support before de-energising [ticks]
  /// Safety controller run inside the plant; resolved against the rig file's directory.
  std::filesystem::path fallback_controller;
};

}  // namespace maglev::config
