// plant_server: a rig (simulated from its YAML) on DDS at 10 kHz. Wiring only.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>

#include "config/config_error.h"
#include "config/controller_config.h"
#include "config/controller_registry.h"
#include "config/rig_config.h"
#include "config/scenario.h"
#include "plant_server/disturbed_rig.h"
#include "plant_server/plant_node.h"
#include "plant_server/udp_rig.h"
#include "transport/loop_clock.h"

namespace {
std::atomic<bool> g_stop{false};
std::atomic<bool> g_abort{false};
void on_signal(int) {
  // First signal: land under the guard, then exit. Second: de-energise and exit now.
  if (g_stop.exchange(true)) g_abort.store(true);
}
}  // namespace

int main(int argc, char** argv) {
  using namespace maglev;
  CLI::App app{"maglev-hil plant server: simulates a rig and runs its 10 kHz loop on DDS"};
  std::string rig_path;
  std::string mode = "realtime";
  int domain = -1;
  std::uint64_t max_ticks = 0;
  transport::RealtimeOptions rt;
  app.add_option("--rig", rig_path, "rig YAML file")->required()->check(CLI::ExistingFile);
  app.add_option(
         "--mode", mode,
         "realtime (wall-clock schedule) | lockstep (as fast as the controllers answer) | paced "
         "(wall-clock schedule, but each tick waits for its answers)")
      ->check(CLI::IsMember({"realtime", "lockstep", "paced"}));
  app.add_option("--domain", domain, "DDS domain (default: MAGLEV_DDS_DOMAIN or 0)");
  app.add_option("--max-ticks", max_ticks, "stop after this many ticks (0: run until Ctrl-C)");
  double lockstep_timeout_s = 0.0;
  app.add_option(
         "--lockstep-timeout", lockstep_timeout_s,
         "lockstep/paced: longest wall-clock wait for a tick's commands [s] (default: the rig's "
         "guard.lockstep_timeout_s)")
      ->check(CLI::PositiveNumber);
  double spin_us = 0.0;
  app.add_option(
         "--spin-us", spin_us,
         "realtime: busy-wait the last SPIN microseconds before each tick (for machines with slow "
         "timer wake-ups, e.g. VMs; costs CPU)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_flag("--sched-fifo", rt.sched_fifo, "run the loop under SCHED_FIFO");
  app.add_option("--priority", rt.fifo_priority, "SCHED_FIFO priority")->check(CLI::Range(1, 99));
  app.add_option("--cpu", rt.cpu, "pin the loop to this CPU");
  app.add_flag("--lock-memory", rt.lock_memory, "mlockall the process");
  std::string io = "sim";
  std::string device;
  double io_timeout_us = 200.0;
  app.add_option("--io", io,
                 "sim (simulate the rig) | udp (a rig I/O board, plant_server/RIG_PROTOCOL.md)")
      ->check(CLI::IsMember({"sim", "udp"}));
  app.add_option("--device", device, "--io udp: the board's HOST:PORT");
  app.add_option("--io-timeout-us", io_timeout_us,
                 "--io udp: longest wait for a tick's sample [us]; a later one is a held tick")
      ->check(CLI::PositiveNumber);
  std::string scenario_path;
  app.add_option("--scenario", scenario_path,
                 "scenario YAML: disturbance forces, sensor models and actuator rails, recorded "
                 "with every sample (experiments/scenarios/)")
      ->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  if (io == "udp" && device.empty()) {
    spdlog::error("plant_server: --io udp needs --device HOST:PORT");
    return 2;
  }

  try {
    const config::RigConfig rig = config::load_rig(rig_path);
    std::unique_ptr<core::Controller> fallback;
    if (!rig.guard.fallback_controller.empty()) {
      const config::ControllerConfig fallback_config =
          config::load_controller(rig.guard.fallback_controller);
      fallback = config::make_controller(fallback_config, rig);
    }
    // With --io udp the board owns the plant's time; the clock modes only decide when the
    // next COMMAND goes out (RIG_PROTOCOL.md "Clock modes").
    std::unique_ptr<plant_server::RigBackend> backend_owner;
    plant_server::UdpRig* udp = nullptr;
    if (io == "udp") {
      plant_server::UdpRigOptions udp_options;
      plant_server::parse_device_address(device, udp_options.host, udp_options.port);
      udp_options.channel_count = static_cast<int>(rig.channels.size());
      udp_options.io_timeout_ns = std::llround(io_timeout_us * 1e3);
      auto owner = std::make_unique<plant_server::UdpRig>(udp_options);
      udp = owner.get();
      backend_owner = std::move(owner);
    } else {
      backend_owner = std::make_unique<plant_server::SimulatedRig>(config::make_plant(rig));
    }
    // A scenario wraps whichever backend runs: forces need the simulator's model, sensor
    // models and rails apply to real I/O too.
    plant_server::ScenarioRig* scenario_rig = nullptr;
    std::string scenario_name, scenario_yaml;
    if (!scenario_path.empty()) {
      const config::Scenario sc =
          config::load_scenario(scenario_path, rig.channel_count(), rig.sample_period_s);
      std::unique_ptr<plant_server::ScenarioRig> owner;
      if (udp != nullptr) {
        owner = std::make_unique<plant_server::ScenarioRig>(
            std::move(backend_owner), nullptr, sc.make_program(), sc.make_sensors(), sc.actuator);
      } else {
        owner = std::make_unique<plant_server::ScenarioRig>(
            config::make_plant(rig), sc.make_program(), sc.make_sensors(), sc.actuator);
      }
      scenario_rig = owner.get();
      backend_owner = std::move(owner);
      scenario_name = sc.name;
      scenario_yaml = sc.yaml_text;
      spdlog::info("plant_server: scenario '{}' ({} disturbance source(s))", sc.name,
                   sc.disturbances.size());
    }
    plant_server::RigBackend& backend = *backend_owner;

    plant_server::LoopSettings settings;
    settings.sample_period_s = rig.sample_period_s;
    settings.hold_ticks = rig.guard.hold_ticks;
    settings.voltage_limits = {rig.limits.voltage_min_v, rig.limits.voltage_max_v};
    settings.current_max_a = rig.limits.current_max_a;
    for (int c = 0; c < rig.channel_count(); ++c)
      settings.support_gap_m[c] = rig.travel[c].support_gap_m;
    settings.landed_tolerance_m = rig.guard.landed_tolerance_m;
    settings.landing_rate_m_s = rig.guard.landing_rate_m_s;
    plant_server::PlantLoop loop(backend, std::move(fallback), settings);

    plant_server::PlantNodeOptions options;
    options.clock = mode == "lockstep" ? plant_server::ClockMode::kLockstep
                    : mode == "paced"  ? plant_server::ClockMode::kPaced
                                       : plant_server::ClockMode::kRealtime;
    options.lockstep_timeout_s =
        lockstep_timeout_s > 0 ? lockstep_timeout_s : rig.guard.lockstep_timeout_s;
    options.supervisor_timeout_s = rig.guard.supervisor_timeout_s;
    options.max_ticks = max_ticks;
    options.spin_s = spin_us * 1e-6;
    auto& info = options.info;
    info.rig(rig.name);
    info.model(rig.model);
    info.mode(mode);
    info.channel_count(static_cast<std::uint32_t>(backend.channel_count()));
    info.hold_ticks(static_cast<std::uint32_t>(rig.guard.hold_ticks));
    info.sample_period_s(rig.sample_period_s);
    info.voltage_min_v(rig.limits.voltage_min_v);
    info.voltage_max_v(rig.limits.voltage_max_v);
    info.current_max_a(rig.limits.current_max_a);
    // PlantInfo carries one range for all channels: the widest.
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
    info.scenario_name(scenario_name.substr(0, 63));
    info.scenario_yaml(scenario_yaml.substr(0, config::kMaxRigYamlLength));
    options.scenario = scenario_rig;

    // Scheduling policy before the participant, so Fast DDS threads inherit it; CPU
    // affinity after, for the loop thread alone (pinning the DDS threads to the loop's
    // CPU would queue command receipt behind the loop).
    transport::RealtimeOptions policy = rt;
    policy.cpu = -1;
    if (const std::string problem = transport::apply_realtime(policy); !problem.empty()) {
      spdlog::warn("plant_server: real-time settings not fully applied: {}", problem);
    }
    transport::ParticipantConfig pc;
    pc.domain_id = domain;
    pc.rig = rig.name;
    pc.name = "plant_server";
    transport::Participant participant(pc);
    plant_server::PlantNode node(participant, loop, options);
    if (rt.cpu >= 0) {
      transport::RealtimeOptions affinity;
      affinity.cpu = rt.cpu;
      if (const std::string problem = transport::apply_realtime(affinity); !problem.empty()) {
        spdlog::warn("plant_server: {}", problem);
      }
    }

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    spdlog::info("plant_server: rig '{}' ({}), {} mode, Ts = {} us, domain {}, {}", rig.name,
                 rig.model, mode, rig.sample_period_s * 1e6, participant.domain_id(),
                 transport::running_sched_fifo() ? "SCHED_FIFO" : "SCHED_OTHER");
    const std::uint64_t ticks = node.run(g_stop, g_abort);
    if (udp != nullptr) {
      if (g_abort.load()) udp->estop();  // a second Ctrl-C cuts the drive on the board too
      udp->drain();
      spdlog::info("plant_server: rig I/O {}: {} invalid_samples={}", device, udp->counters_text(),
                   loop.invalid_samples());
    }
    spdlog::info(
        "plant_server: stopped after {} ticks ({:.3f} s plant time); deadline misses {}, trace "
        "drops {}, schedule slips {}, lockstep timeouts {}, DDS write errors {}",
        ticks, static_cast<double>(ticks) * rig.sample_period_s, node.deadline_misses(),
        node.trace_dropped(), node.schedule_slips(), node.lockstep_timeouts(), node.write_errors());
    const auto& rtt = node.run_round_trip();
    const auto& late = node.run_lateness();
    spdlog::info(
        "plant_server: loop figures: round trip p50 {:.1f} us, p99 {:.1f} us, max {:.1f} us over "
        "{} "
        "answers ({} late); wake-up lateness p99 {:.1f} us, max {:.1f} us; tick work p50 {:.1f} "
        "us, p99 {:.1f} us; {}",
        rtt.percentile_ns(0.5) * 1e-3, rtt.percentile_ns(0.99) * 1e-3, rtt.max_ns() * 1e-3,
        rtt.count(), node.late_answers(), late.percentile_ns(0.99) * 1e-3, late.max_ns() * 1e-3,
        node.run_tick_compute().percentile_ns(0.5) * 1e-3,
        node.run_tick_compute().percentile_ns(0.99) * 1e-3,
        transport::running_sched_fifo() ? "SCHED_FIFO" : "SCHED_OTHER");
    return 0;
  } catch (const config::ConfigError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("plant_server: {}", e.what());
    return 1;
  }
}
