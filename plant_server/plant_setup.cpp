#include "plant_server/plant_setup.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "config/controller_config.h"
#include "config/controller_registry.h"
#include "config/scenario.h"
#include "plant_server/disturbed_rig.h"
#include "plant_server/udp_rig.h"

namespace maglev::plant_server {

LoopSettings loop_settings(const config::RigConfig& rig) {
  LoopSettings settings;
  settings.sample_period_s = rig.sample_period_s;
  settings.guard = rig.guard;
  settings.voltage_limits = {rig.limits.voltage_min_v, rig.limits.voltage_max_v};
  settings.current_max_a = rig.limits.current_max_a;
  for (int c = 0; c < rig.channel_count(); ++c)
    settings.support_gap_m[c] = rig.travel[c].support_gap_m;
  return settings;
}

ClockMode parse_clock_mode(std::string_view mode) {
  if (mode == "realtime") return ClockMode::kRealtime;
  if (mode == "lockstep") return ClockMode::kLockstep;
  if (mode == "paced") return ClockMode::kPaced;
  throw std::invalid_argument("unknown clock mode '" + std::string(mode) +
                              "' (realtime | lockstep | paced)");
}

namespace {

std::unique_ptr<UdpRig> make_udp_rig(const config::RigConfig& rig, const RigIo& io) {
  UdpRigOptions options;
  parse_device_address(io.device, options.host, options.port);
  options.channel_count = rig.channel_count();
  options.io_timeout_ns = std::llround(io.io_timeout_us * 1e3);
  return std::make_unique<UdpRig>(options);
}

}  // namespace

RigAssembly assemble_rig(const config::RigConfig& rig, const RigIo& io) {
  if (io.kind != "sim" && io.kind != "udp") {
    throw std::invalid_argument("unknown rig I/O '" + io.kind + "' (sim | udp)");
  }
  RigAssembly out;
  // With udp the board owns the plant's time; the clock modes only decide when the next
  // COMMAND goes out (RIG_PROTOCOL.md "Clock modes").
  if (io.kind == "udp") {
    auto udp = make_udp_rig(rig, io);
    out.udp = udp.get();
    out.backend = std::move(udp);
  } else {
    out.backend = std::make_unique<SimulatedRig>(config::make_plant(rig));
  }
  if (io.scenario.empty()) return out;

  const config::Scenario sc =
      config::load_scenario(io.scenario, rig.channel_count(), rig.sample_period_s);
  std::unique_ptr<ScenarioRig> wrapper;
  if (out.udp != nullptr) {
    if (!sc.rotor_speed.empty())
      throw config::ConfigError(sc.path.string(), sc.rotor_speed_line, "rotor_speed",
                                "drives the simulated rotor; with rig I/O the rig's own drive "
                                "sets the speed");
    wrapper = std::make_unique<ScenarioRig>(std::move(out.backend), nullptr, sc.make_program(),
                                            sc.make_sensors(), sc.actuator);
  } else {
    auto model = config::make_plant(rig);
    auto* rotor = dynamic_cast<core::AmbRotorPlant*>(model.get());
    const double initial_speed_rad_s = rotor != nullptr ? rotor->rotor_speed_rad_s() : 0.0;
    wrapper = std::make_unique<ScenarioRig>(std::move(model), sc.make_program(), sc.make_sensors(),
                                            sc.actuator);
    if (!sc.rotor_speed.empty()) {
      if (rotor == nullptr)
        throw config::ConfigError(
            sc.path.string(), sc.rotor_speed_line, "rotor_speed",
            "needs a rotor: rig '" + rig.name + "' is a '" + rig.model + "' model, not amb_rotor");
      wrapper->set_rotor_speed_profile(
          rotor, core::RotorSpeedProfile(initial_speed_rad_s, sc.rotor_speed));
    }
  }
  out.scenario = wrapper.get();
  out.backend = std::move(wrapper);
  out.scenario_name = sc.name;
  out.scenario_yaml = sc.yaml_text;
  out.disturbance_count = sc.disturbances.size();
  out.injection = sc.make_injection();
  return out;
}

std::unique_ptr<core::Controller> make_fallback_controller(const config::RigConfig& rig) {
  if (rig.guard.fallback_controller.empty()) return nullptr;
  return config::make_controller(config::load_controller(rig.guard.fallback_controller), rig);
}

transport::wire::PlantInfo plant_info(const config::RigConfig& rig, std::string_view mode,
                                      const RigAssembly& assembly) {
  transport::wire::PlantInfo info;
  info.rig(rig.name);
  info.model(rig.model);
  info.mode(std::string(mode));
  info.channel_count(static_cast<std::uint32_t>(assembly.backend->channel_count()));
  info.hold_ticks(static_cast<std::uint32_t>(rig.guard.hold_ticks));
  info.sample_period_s(rig.sample_period_s);
  info.voltage_min_v(rig.limits.voltage_min_v);
  info.voltage_max_v(rig.limits.voltage_max_v);
  info.current_max_a(rig.limits.current_max_a);
  double gap_min_m = rig.travel[0].magnet_face_gap_m, gap_max_m = rig.travel[0].support_gap_m;
  for (const config::ChannelTravel& t : rig.travel) {
    gap_min_m = std::min(gap_min_m, t.magnet_face_gap_m);
    gap_max_m = std::max(gap_max_m, t.support_gap_m);
  }
  info.gap_min_m(gap_min_m);
  info.gap_max_m(gap_max_m);
  info.operating_gap_m(rig.travel[0].operating_gap_m);
  for (const auto& name : rig.channels) info.channel_names().push_back(name);
  info.rig_yaml(rig.yaml_text.substr(0, config::kMaxRigYamlLength));
  info.scenario_name(assembly.scenario_name.substr(0, 63));
  info.scenario_yaml(assembly.scenario_yaml.substr(0, config::kMaxRigYamlLength));
  return info;
}

}  // namespace maglev::plant_server
