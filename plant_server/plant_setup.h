// From a rig file to the parts plant_server wires together: the loop's settings, what
// PlantInfo announces, the backend (simulator or rig I/O, optionally under a scenario) and the
// fallback controller. Kept out of main.cpp so each conversion is a tested function.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "config/rig_config.h"
#include "core/controller.h"
#include "core/injection.h"
#include "plant_server/plant_loop.h"
#include "plant_server/plant_node.h"
#include "plant_server/rig_backend.h"
#include "transport/wire_types.h"

namespace maglev::plant_server {

class ScenarioRig;
class UdpRig;

/// The loop's settings as the rig file gives them: Ts, the guard, limits, support gaps.
LoopSettings loop_settings(const config::RigConfig& rig);

/// "realtime" | "lockstep" | "paced"; std::invalid_argument otherwise.
ClockMode parse_clock_mode(std::string_view mode);

/// Where the rig's samples come from and its voltages go.
struct RigIo {
  std::string kind = "sim";        ///< "sim" (simulate the rig's model) | "udp" (a rig I/O board)
  std::string device;              ///< udp: the board's HOST:PORT
  double io_timeout_us = 200.0;    ///< udp: longest wait for a tick's sample [us]
  std::filesystem::path scenario;  ///< empty: none; else a scenario YAML wrapping the backend
};

/// The backend plant_server runs, and views of the parts main() needs afterwards.
struct RigAssembly {
  std::unique_ptr<RigBackend> backend;
  UdpRig* udp = nullptr;            ///< the rig I/O board, when kind == "udp"
  ScenarioRig* scenario = nullptr;  ///< the scenario wrapper, when a scenario is given
  std::string scenario_name;        ///< empty without a scenario
  std::string scenario_yaml;
  std::size_t disturbance_count = 0;
  /// The scenario's test voltage, for PlantLoop::set_injection (empty without one). A voltage
  /// at the controller output means the same on real I/O as on the simulator, so it is taken
  /// with either backend; the guard's limits bound it (plant_loop.h).
  core::Multisine injection;
};

/// Builds the backend: the rig's simulator or a UdpRig, wrapped by a ScenarioRig when
/// io.scenario is set (forces need the simulator's model; sensor models and rails apply to
/// real I/O too). Throws ConfigError for a bad scenario, std::invalid_argument for a bad
/// device address, std::runtime_error when the board does not answer.
RigAssembly assemble_rig(const config::RigConfig& rig, const RigIo& io);

/// The rig's safety controller (guard.fallback_controller), built for the rig.
std::unique_ptr<core::Controller> make_fallback_controller(const config::RigConfig& rig);

/// What plant/info announces about the rig (published once, transient local). PlantInfo has
/// one gap range for all channels: the widest.
transport::wire::PlantInfo plant_info(const config::RigConfig& rig, std::string_view mode,
                                      const RigAssembly& assembly);

}  // namespace maglev::plant_server
