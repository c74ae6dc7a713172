// plant_server: a rig (simulated from its YAML, or a rig I/O board) on DDS at 10 kHz. Wiring only.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <thread>

#include "config/config_error.h"
#include "config/rig_config.h"
#include "plant_server/disturbed_rig.h"
#include "plant_server/plant_node.h"
#include "plant_server/plant_setup.h"
#include "plant_server/udp_rig.h"
#include "transport/loop_clock.h"
#include "transport/thread_guard.h"

namespace {
std::atomic<bool> g_stop{false};
std::atomic<bool> g_abort{false};
std::atomic<bool> g_dds_thread_died{false};
void on_signal(int) {
  // First signal: land under the guard, then exit. Second: de-energise and exit now.
  if (g_stop.exchange(true)) g_abort.store(true);
}

struct Arguments {
  std::string rig_path;
  std::string mode = "realtime";
  int domain = -1;
  std::uint64_t max_ticks = 0;
  double lockstep_timeout_s = 0.0;  // 0: the rig's guard.lockstep_timeout_s
  double spin_us = 0.0;
  double answer_poll_us = 0.0;
  int trace_readers = 1;
  std::string sample_writer = "auto";
  std::string peer_isolation = "auto";
  std::string loop_channel = "on";
  bool time_wake_on_cpu = false;
  double slice_us = 100;  // bench/README: ~3x fewer late answers under SCHED_OTHER
  maglev::transport::RealtimeOptions realtime;
  maglev::plant_server::RigIo io;
};

void add_options(CLI::App& app, Arguments& a) {
  app.add_option("--rig", a.rig_path, "rig YAML file")->required()->check(CLI::ExistingFile);
  app.add_option(
         "--mode", a.mode,
         "realtime (wall-clock schedule) | lockstep (as fast as the controllers answer) | paced "
         "(wall-clock schedule, but each tick waits for its answers)")
      ->check(CLI::IsMember({"realtime", "lockstep", "paced"}));
  app.add_option("--domain", a.domain, "DDS domain (default: MAGLEV_DDS_DOMAIN or 0)");
  app.add_option("--max-ticks", a.max_ticks, "stop after this many ticks (0: run until Ctrl-C)");
  app.add_option("--lockstep-timeout", a.lockstep_timeout_s,
                 "lockstep/paced: longest wall-clock wait for a tick's commands [s] (default: "
                 "the rig's guard.lockstep_timeout_s)")
      ->check(CLI::PositiveNumber);
  app.add_option("--spin-us", a.spin_us,
                 "realtime: busy-wait the last SPIN microseconds before each tick (for machines "
                 "with slow timer wake-ups, e.g. VMs; costs CPU)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--sample-writer", a.sample_writer,
                 "loop: plant/sample is written by the loop thread | thread: by a thread of its "
                 "own, so that no Fast DDS lock can hold up the loop and its guard (one wake-up "
                 "more per tick) | auto (default): thread with real rig I/O (--io udp), whose "
                 "physics does not wait for a stalled loop; loop for a simulator, whose does")
      ->check(CLI::IsMember({"auto", "thread", "loop"}));
  app.add_option("--peer-isolation", a.peer_isolation,
                 "on: plant/sample and controller/command over the UDP loopback, so no controller "
                 "can hold a lock a plant thread waits on | off: both by Fast DDS data sharing, "
                 "faster (bench/README.md), but a controller killed or stopped at the wrong "
                 "instant makes the plant land, and with --loop-channel off Fast DDS 2.9 crashed "
                 "the plant in its data-sharing listener (2 of 3 15 s runs, 2026-12-18); "
                 "simulator only | auto (default): on")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  app.add_option("--loop-channel", a.loop_channel,
                 "on (default): plant/sample and controller/command also through the rig's loop "
                 "channel in /dev/shm, for the controllers of this host (lock-free shared memory, "
                 "one wake-up per direction; DDS for the others) | off: DDS only")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--trace-readers", a.trace_readers,
                 "before tick 0, wait up to 3 s for this many plant/trace readers, so the "
                 "recording starts at seq 0 (2 with a recorder process: it and the supervisor)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--answer-poll-us", a.answer_poll_us,
                 "lockstep/paced: poll this long for a tick's answers before sleeping on them "
                 "(one wake-up less per tick when they come within it; costs CPU)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_flag("--time-wake-on-cpu", a.time_wake_on_cpu,
               "also time the loop thread's own CPU time in the controllers' wake-up call "
               "(bench/loop-bench.sh; two system calls more per tick)");
  app.add_flag("--sched-fifo", a.realtime.sched_fifo, "run the loop under SCHED_FIFO");
  app.add_option("--priority", a.realtime.fifo_priority, "SCHED_FIFO priority")
      ->check(CLI::Range(1, 99));
  app.add_option("--cpu", a.realtime.cpu, "pin the loop to this CPU");
  app.add_flag("--lock-memory", a.realtime.lock_memory, "mlockall the process");
  app.add_option("--slice-us", a.slice_us,
                 "under SCHED_OTHER, the loop thread asks the scheduler for this time slice [us] "
                 "(EEVDF, Linux >= 6.12): its timer wake-ups then preempt CPU-bound threads; 0 "
                 "leaves the kernel's default (about 3 ms)")
      ->check(CLI::Range(0.0, 100000.0));
  app.add_option("--io", a.io.kind,
                 "sim (simulate the rig) | udp (a rig I/O board, plant_server/RIG_PROTOCOL.md)")
      ->check(CLI::IsMember({"sim", "udp"}));
  app.add_option("--device", a.io.device, "--io udp: the board's HOST:PORT");
  app.add_option("--io-timeout-us", a.io.io_timeout_us,
                 "--io udp: longest wait for a tick's sample [us]; a later one is a held tick")
      ->check(CLI::PositiveNumber);
  app.add_option("--scenario", a.io.scenario,
                 "scenario YAML: disturbance forces, sensor models and actuator rails, recorded "
                 "with every sample (experiments/scenarios/)")
      ->check(CLI::ExistingFile);
}

const char* policy_name() {
  return maglev::transport::running_sched_fifo() ? "SCHED_FIFO" : "SCHED_OTHER";
}

void log_run_summary(const maglev::plant_server::PlantNode& node, std::uint64_t ticks,
                     double sample_period_s) {
  spdlog::info(
      "plant_server: stopped after {} ticks ({:.3f} s plant time); deadline misses {}, trace "
      "drops {}, schedule slips {}, lockstep timeouts {}, DDS write errors {}",
      ticks, static_cast<double>(ticks) * sample_period_s, node.deadline_misses(),
      node.trace_dropped(), node.schedule_slips(), node.lockstep_timeouts(), node.write_errors());
  const auto& rtt = node.run_round_trip();
  const auto& late = node.run_lateness();
  spdlog::info(
      "plant_server: loop figures: round trip p50 {:.1f} us, p99 {:.1f} us, max {:.1f} us over "
      "{} answers ({} late); wake-up lateness p99 {:.1f} us, max {:.1f} us; tick work p50 "
      "{:.1f} us, p99 {:.1f} us (the sample write p50 {:.1f} us, p99 {:.1f} us; the rest p50 "
      "{:.1f} us, p99 {:.1f} us); coils driven p50 {:.1f} us, p99 {:.1f} us after the wake-up; "
      "then the controllers' wake-up call p50 {:.1f} us, p99 {:.1f} us (tick work with it p50 "
      "{:.1f} us, p99 {:.1f} us), a system call at {:.1f} % of the ticks; {}",
      rtt.percentile_ns(0.5) * 1e-3, rtt.percentile_ns(0.99) * 1e-3, rtt.max_ns() * 1e-3,
      rtt.count(), node.late_answers(), late.percentile_ns(0.99) * 1e-3, late.max_ns() * 1e-3,
      node.run_tick_compute().percentile_ns(0.5) * 1e-3,
      node.run_tick_compute().percentile_ns(0.99) * 1e-3,
      node.run_sample_write().percentile_ns(0.5) * 1e-3,
      node.run_sample_write().percentile_ns(0.99) * 1e-3,
      node.run_tick_local().percentile_ns(0.5) * 1e-3,
      node.run_tick_local().percentile_ns(0.99) * 1e-3,
      node.run_coils_driven().percentile_ns(0.5) * 1e-3,
      node.run_coils_driven().percentile_ns(0.99) * 1e-3,
      node.run_wake_call().percentile_ns(0.5) * 1e-3,
      node.run_wake_call().percentile_ns(0.99) * 1e-3,
      node.run_tick_with_wake().percentile_ns(0.5) * 1e-3,
      node.run_tick_with_wake().percentile_ns(0.99) * 1e-3,
      ticks > 0 ? 100.0 * static_cast<double>(node.loop_wake_calls()) / static_cast<double>(ticks)
                : 0.0,
      policy_name());
  if (node.run_wake_on_cpu().count() > 0) {
    spdlog::info(
        "plant_server: on the loop thread's CPU time, the wake-up call p50 {:.1f} us, p99 {:.1f} "
        "us (tick work with it p50 {:.1f} us, p99 {:.1f} us); the rest of its wall time a woken "
        "controller ran on this CPU",
        node.run_wake_on_cpu().percentile_ns(0.5) * 1e-3,
        node.run_wake_on_cpu().percentile_ns(0.99) * 1e-3,
        node.run_tick_with_wake_on_cpu().percentile_ns(0.5) * 1e-3,
        node.run_tick_with_wake_on_cpu().percentile_ns(0.99) * 1e-3);
  }
}

/// Scheduling policy before the participant, so Fast DDS threads inherit it; CPU affinity
/// after (apply_loop_affinity), for the loop thread alone: pinning the DDS threads to the
/// loop's CPU would queue command receipt behind the loop.
void apply_scheduling_policy(maglev::transport::RealtimeOptions policy) {
  policy.cpu = -1;
  if (const std::string problem = maglev::transport::apply_realtime(policy); !problem.empty()) {
    spdlog::warn("plant_server: real-time settings not fully applied: {}", problem);
  }
}
void apply_loop_affinity(int cpu) {
  if (cpu < 0) return;
  maglev::transport::RealtimeOptions affinity;
  affinity.cpu = cpu;
  if (const std::string problem = maglev::transport::apply_realtime(affinity); !problem.empty()) {
    spdlog::warn("plant_server: {}", problem);
  }
}

int run(const Arguments& a) {
  using namespace maglev;
  const config::RigConfig rig = config::load_rig(a.rig_path);
  plant_server::RigAssembly assembly = plant_server::assemble_rig(rig, a.io);
  if (assembly.scenario != nullptr) {
    spdlog::info("plant_server: scenario '{}' ({} disturbance source(s))", assembly.scenario_name,
                 assembly.disturbance_count);
  }
  plant_server::LoopSettings settings = plant_server::loop_settings(rig);
  if (a.lockstep_timeout_s > 0) settings.guard.lockstep_timeout_s = a.lockstep_timeout_s;
  plant_server::PlantLoop loop(*assembly.backend, plant_server::make_fallback_controller(rig),
                               settings);
  if (!assembly.injection.empty()) {
    const core::Multisine& d = assembly.injection;
    spdlog::info(
        "plant_server: injecting a {}-line multisine at channel {}'s controller output while "
        "levitating: {} V per line, peak {:.3g} V, period {} s ({} to {} Hz)",
        d.spec().harmonics.size(), d.channel(), d.spec().amplitude_v, d.peak_v(), d.spec().period_s,
        d.line_frequency_hz(0), d.line_frequency_hz(d.spec().harmonics.size() - 1));
    loop.set_injection(std::move(assembly.injection));
  }

  plant_server::PlantNodeOptions options;
  options.clock = plant_server::parse_clock_mode(a.mode);
  options.max_ticks = a.max_ticks;
  options.spin_s = a.spin_us * 1e-6;
  options.answer_poll_s = a.answer_poll_us * 1e-6;
  options.time_wake_on_cpu = a.time_wake_on_cpu;
  options.trace_readers = a.trace_readers;
  // A stalled loop freezes simulated physics with it, so for a simulator the cheaper write from
  // the loop costs no safety; a real object keeps falling while a Fast DDS lock is held.
  options.sample_writer_thread =
      a.sample_writer == "thread" || (a.sample_writer == "auto" && a.io.kind == "udp");
  // `auto` is `on` everywhere. With the loop channel the controllers of this host no longer use
  // the DDS loop topics, so isolating those costs only DDS-only controllers; without it, the
  // plant's data-sharing command reader crashed inside Fast DDS 2.9
  // (DataSharingListener::process_new_data) in 2 of 3 realtime runs of 15 s with servo + PD
  // over DDS, and 0 of 3 with isolation.
  options.peer_isolation = a.peer_isolation != "off";
  options.loop_channel = a.loop_channel == "on";
  options.info = plant_server::plant_info(rig, a.mode, assembly);
  options.scenario = assembly.scenario;

  apply_scheduling_policy(a.realtime);
  // Longer than the loop takes to notice missing commands and engage its guard (hold_ticks, in
  // lockstep up to hold_ticks lockstep timeouts: 50 x 50 ms for the shipped rigs).
  transport::install_thread_guard(
      {.process = "plant_server",
       .consequence = "the loop holds and its guard lands the object, then the process exits",
       .grace = std::chrono::seconds(5),
       .stop = &g_stop,
       .failed = &g_dds_thread_died});
  transport::ParticipantConfig pc;
  pc.domain_id = a.domain;
  pc.rig = rig.name;
  pc.name = "plant_server";
  transport::Participant participant(pc);
  if (participant.security_enabled() && options.loop_channel) {
    // The loop channel's shared memory is outside DDS Security: nothing would authenticate a
    // command posted there.
    spdlog::info(
        "plant_server: DDS Security identity {}: the loop channel is off, the loop runs "
        "over secured DDS",
        participant.identity());
    options.loop_channel = false;
  }
  plant_server::PlantNode node(participant, loop, options);
  apply_loop_affinity(a.realtime.cpu);
  if (a.slice_us > 0 && !a.realtime.sched_fifo) {
    const auto slice_ns = static_cast<std::int64_t>(a.slice_us * 1e3);
    if (const std::string problem = transport::set_thread_slice(slice_ns); !problem.empty()) {
      spdlog::warn("plant_server: {}", problem);
    }
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  spdlog::info("plant_server: rig '{}' ({}), {} mode, Ts = {} us, domain {}, {}", rig.name,
               rig.model, a.mode, rig.sample_period_s * 1e6, participant.domain_id(),
               policy_name());
  const std::uint64_t ticks = node.run(g_stop, g_abort);
  if (assembly.udp != nullptr) {
    if (g_abort.load()) assembly.udp->estop();  // a second Ctrl-C cuts the drive on the board too
    assembly.udp->drain();
    spdlog::info("plant_server: rig I/O {}: {} invalid_samples={}", a.io.device,
                 assembly.udp->counters_text(), loop.invalid_samples());
  }
  log_run_summary(node, ticks, rig.sample_period_s);
  if (g_dds_thread_died.load() || node.sample_writer_stuck()) {
    // Tearing DDS down would join the parked or stuck thread, which never ends, and can throw
    // the same "owner died" on this thread: the coils are at 0 V (run() de-energised them).
    spdlog::error("plant_server: a DDS thread {} during the run; the guard landed the object",
                  g_dds_thread_died.load() ? "died" : "got stuck");
    spdlog::default_logger()->flush();
    std::_Exit(3);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"maglev-hil plant server: simulates a rig and runs its 10 kHz loop on DDS"};
  Arguments arguments;
  add_options(app, arguments);
  CLI11_PARSE(app, argc, argv);
  if (arguments.io.kind == "udp" && arguments.io.device.empty()) {
    spdlog::error("plant_server: --io udp needs --device HOST:PORT");
    return 2;
  }
  if (arguments.io.kind == "udp" && arguments.peer_isolation == "off") {
    // A real object falls when the plant's threads die or block: no lock shared with controllers.
    spdlog::error(
        "plant_server: --peer-isolation off is for the simulator only; with real rig I/O "
        "(--io udp) a controller killed or stopped while it holds a lock in shared memory would "
        "make the plant land");
    return 2;
  }
  if (arguments.mode == "lockstep" && arguments.realtime.sched_fifo) {
    // Lockstep has no deadline to keep; under SCHED_FIFO its busy loop only takes the CPUs from
    // the SCHED_OTHER supervisor and DDS threads (measured: the ball no longer levitates).
    spdlog::error(
        "plant_server: --sched-fifo has no use in lockstep mode and starves the rest of "
        "the system; use it with --mode realtime or paced");
    return 2;
  }
  try {
    return run(arguments);
  } catch (const maglev::config::ConfigError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("plant_server: {}", e.what());
    return 1;
  }
}
