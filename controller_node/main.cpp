// controller_node: hosts one controller from a YAML file on a rig's DDS partition.
// Wiring only: configuration → controller → real-time settings → participant → writers →
// host, trace and status threads → the plant/sample reader whose callback answers each sample.
#include <pthread.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>

#include "config/controller_registry.h"
#include "config/plugin_library.h"
#include "controller_node/command_trace.h"
#include "controller_node/controller_host.h"
#include "controller_node/id_claim.h"
#include "controller_node/isolated_load.h"
#include "controller_node/loop_channel_answerer.h"
#include "controller_node/publishers.h"
#include "tools/alloc_check/thread_allocations.h"
#include "transport/dds_reader.h"
#include "transport/dds_writer.h"
#include "transport/loop_clock.h"
#include "transport/thread_guard.h"
#include "transport/topics.h"
#include "transport/wire_types.h"

namespace {

namespace cn = maglev::controller_node;
namespace tp = maglev::transport;
namespace wire = maglev::msg;

constexpr int kExitBadConfig = 2;
constexpr int kExitRuntime = 1;
constexpr int kExitDdsThreadDied = 3;
constexpr int kExitDuplicateId = 4;  // another process holds this controller id

struct Options {
  std::string config_path;
  int domain = -1;
  std::string rig;
  tp::RealtimeOptions realtime;
  double claim_listen_s = 1.0;
  std::string loop_channel = "auto";
  double slice_us = 100;  // bench/README: ~3x fewer late answers under SCHED_OTHER
  bool check_allocations = false;
  bool check_config = false;
};

const cn::AllocationProbe kAllocationProbe{
    .arm = &maglev::alloc::arm,
    .disarm = &maglev::alloc::disarm,
    .count = &maglev::alloc::thread_allocations,
};

/// What --check-config prints: the controller as the node would run it.
void print_loaded(const maglev::config::ControllerConfig& config,
                  const maglev::config::RigConfig& rig, const maglev::core::Controller& law) {
  std::printf("controller '%s': type %s (kind %.*s)%s%s\n", config.id.c_str(), config.type.c_str(),
              static_cast<int>(law.kind().size()), law.kind().data(),
              config.plugin_library.empty() ? "" : ", plugin ",
              config.plugin_library.string().c_str());
  std::printf(
      "  designed on rig '%s' (%s, %d channel%s) at Ts = %g s, clamps to [%g, %g] V, "
      "compute budget %g us\n",
      rig.name.c_str(), rig.model.c_str(), law.channel_count(), law.channel_count() == 1 ? "" : "s",
      law.sample_period_s(), law.voltage_limits().min_v, law.voltage_limits().max_v,
      config.compute_budget_s * 1e6);
}

int run(const Options& options) {
  maglev::config::ControllerConfig config;
  maglev::config::RigConfig rig;
  std::unique_ptr<maglev::core::Controller> controller;
  // A plugin's code runs while the file loads; should it crash, it crashes a child, and this
  // process reports it before any participant exists: the rig never sees this node.
  if (maglev::config::controller_file_uses_plugin(options.config_path)) {
    if (auto crash = cn::crash_of_isolated_load([&] {
          const auto c = maglev::config::load_controller(options.config_path);
          maglev::config::make_controller(c, maglev::config::load_design_rig(c));
        })) {
      spdlog::error("bad configuration: {}: {}", options.config_path, *crash);
      return kExitBadConfig;
    }
  }
  try {
    config = maglev::config::load_controller(options.config_path);
    rig = maglev::config::load_design_rig(config);
    controller = maglev::config::make_controller(config, rig);
    // E.g. paper 002's zero-power law has an unstable controller pole: the operator must know.
    for (const std::string& warning : maglev::config::controller_warnings(config, rig)) {
      spdlog::warn("{}", warning);
    }
  } catch (const maglev::config::ConfigError& e) {
    spdlog::error("bad configuration: {}", e.what());
    return kExitBadConfig;
  }
  if (options.check_config) {
    print_loaded(config, rig, *controller);
    return 0;
  }

  const sigset_t stop_signals = tp::block_stop_signals();
  // Before the participant: Fast DDS threads inherit the scheduling policy and affinity.
  if (const std::string failed = tp::apply_realtime(options.realtime); !failed.empty()) {
    spdlog::error("real-time settings not applied: {}", failed);
    return kExitRuntime;
  }

  // A Fast DDS thread that dies stops this process at once: its samples or statuses are lost,
  // and the supervisor and the plant's guard handle a lost controller as designed.
  std::atomic<bool> dds_thread_died{false};
  tp::install_thread_guard(
      {.process = "controller_node",
       .consequence = "this controller stops answering and the process exits (status 3)",
       .failed = &dds_thread_died});

  tp::ParticipantConfig participant_config;
  participant_config.domain_id = options.domain;
  participant_config.rig = options.rig.empty() ? rig.name : options.rig;
  participant_config.name = "controller_node/" + config.id;
  tp::Participant participant(participant_config);

  tp::Writer<wire::VoltageCommandPubSubType> command_writer(
      participant, tp::topics::kControllerCommand, tp::QosRole::kCommand);
  tp::Writer<wire::ControllerTracePubSubType> trace_writer(
      participant, tp::topics::kControllerTrace, tp::QosRole::kTrace);
  tp::Writer<wire::ControllerStatusPubSubType> status_writer(
      participant, tp::topics::kControllerStatus, tp::QosRole::kStatus);
  // What this process runs, for every recording made while it lives (latched).
  tp::Writer<wire::ControllerInfoPubSubType> info_writer(participant, tp::topics::kControllerInfo,
                                                         tp::QosRole::kLatched);
  {
    wire::ControllerInfo info;
    info.controller_key(tp::controller_key(config.id));
    info.controller_id(config.id);
    info.type(config.type);
    info.description(config.description.substr(0, 255));
    info.config_path(config.path.string().substr(0, 255));
    info.config_yaml(config.yaml_text.substr(0, 16383));
    if (config.yaml_text.size() > 16383) {
      spdlog::warn("{}: {} bytes; the recordings keep the first 16383", config.path.string(),
                   config.yaml_text.size());
    }
    if (!info_writer.write(info)) spdlog::warn("controller/info not written");
  }

  cn::HostOptions host_options;
  host_options.compute_budget_ns = static_cast<std::int64_t>(config.compute_budget_s * 1e9);
  if (options.check_allocations) host_options.allocation_probe = &kAllocationProbe;
  cn::ControllerHost host(std::move(controller), config.id, nullptr, host_options);
  auto trace = std::make_unique<cn::CommandTrace>(host.key());  // ~1 MB ring: not on the stack
  cn::TracePublisher trace_publisher(*trace, trace_writer);
  cn::IdClaim claim(config.id, cn::process_origin(), cn::wall_now_ns(), options.claim_listen_s);
  cn::StatusPublisher status_publisher(host, config.description, claim, status_writer);

  // Another process with this id and an older claim: stop answering (IdClaim did) and leave
  // through the same sigwait as a stop signal.
  std::mutex yield_mutex;
  std::string yield_reason;
  std::atomic<bool> yielded{false};
  auto claim_reader = std::make_unique<tp::Reader<wire::ControllerStatusPubSubType>>(
      participant, tp::topics::kControllerStatus, tp::QosRole::kStatus,
      [&](const wire::ControllerStatus& status, const eprosima::fastdds::dds::SampleInfo&) {
        if (yielded.load()) return;
        if (auto why = claim.on_status(status, cn::wall_now_ns())) {
          {
            std::lock_guard lock(yield_mutex);
            yield_reason = std::move(*why);
          }
          if (!yielded.exchange(true)) ::kill(::getpid(), SIGTERM);
        }
      });

  spdlog::info("controller '{}' ({}, key {:#010x}) on rig/{} domain {}{}{}", config.id, config.type,
               host.key(), participant.rig(), participant.domain_id(),
               tp::running_sched_fifo() ? ", SCHED_FIFO" : "",
               options.check_allocations ? ", checking every step for allocations" : "");
  if (!config.plugin_library.empty()) {
    spdlog::info("law from plugin {} (compute budget {:.1f} us)", config.plugin_library.string(),
                 config.compute_budget_s * 1e6);
  }

  // The 10 kHz path, on whichever thread delivers the sample: answers at once, never blocks.
  // Only while the answerer takes over from the DDS reader can both deliver at once; the mutex
  // is uncontended otherwise.
  std::mutex answer_mutex;
  auto answer = [&](const wire::PlantSample& sample,
                    std::int64_t received_ns) -> const wire::VoltageCommand* {
    std::lock_guard lock(answer_mutex);
    // The host still follows the plant while the claim listens, so it tracks when it starts.
    const wire::VoltageCommand* command = host.on_sample(sample, received_ns);
    if (command == nullptr || !claim.may_answer(cn::wall_now_ns())) return nullptr;
    trace->push(*command);
    return command;
  };
  std::mutex reader_mutex;
  std::unique_ptr<tp::Reader<wire::PlantSamplePubSubType>> sample_reader;
  auto drop_dds_reader = [&] {
    std::lock_guard lock(reader_mutex);
    sample_reader.reset();
  };
  // On the plant's host: its loop channel (one futex wake-up per direction, no lock shared
  // with the plant); elsewhere, or with --loop-channel dds, plant/sample over DDS.
  std::unique_ptr<cn::LoopChannelAnswerer> answerer;
  std::string loop_channel = options.loop_channel;
  if (participant.security_enabled() && loop_channel != "dds") {
    spdlog::info("DDS Security identity {}: answering over secured DDS, not the loop channel",
                 participant.identity());
    loop_channel = "dds";
  }
  if (loop_channel != "dds") {
    answerer = std::make_unique<cn::LoopChannelAnswerer>(
        participant.domain_id(), participant.rig(), answer, drop_dds_reader,
        static_cast<std::int64_t>(options.slice_us * 1e3), participant.origin());
  }
  if (loop_channel == "dds" || (loop_channel == "auto" && !answerer->attached())) {
    std::lock_guard lock(reader_mutex);
    if (!answerer || !answerer->attached()) {
      sample_reader = std::make_unique<tp::Reader<wire::PlantSamplePubSubType>>(
          participant, tp::topics::kPlantSample, tp::QosRole::kLoop,
          [&](const wire::PlantSample& sample, const eprosima::fastdds::dds::SampleInfo&) {
            if (answerer && answerer->attached()) return;  // the loop channel answers now
            if (const wire::VoltageCommand* command = answer(sample, tp::monotonic_ns())) {
              command_writer.write(*command);
            }
          });
    }
  }

  const int signal = tp::wait_for_stop_signal(stop_signals, dds_thread_died, "controller_node",
                                              kExitDdsThreadDied);
  const bool yielding = yielded.exchange(true);
  if (yielding) {
    std::lock_guard lock(yield_mutex);
    spdlog::error("{}", yield_reason);
  } else {
    spdlog::info("{}: stopping", signal == SIGINT ? "SIGINT" : "SIGTERM");
  }

  if (answerer) answerer->stop();
  drop_dds_reader();  // no more callbacks
  claim_reader.reset();
  trace_publisher.stop();  // final flush
  status_publisher.stop();
  if (yielding) status_publisher.publish_yield();
  const cn::HostCounters& n = host.counters();
  spdlog::info(
      "answered {} of {} samples; {} skipped on the wire, {} rejected, {} withheld; "
      "{} trace messages, {} commands lost from the trace; {} steps over the compute budget",
      n.commands_sent, n.samples_received, n.samples_skipped, n.samples_rejected,
      n.commands_withheld, trace_publisher.messages_published(), trace->dropped_total(),
      n.steps_over_budget);
  return yielding ? kExitDuplicateId : 0;
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("controller_node"));
  CLI::App app{"Hosts one maglev controller: answers every plant/sample with a VoltageCommand."};
  Options options;
  app.add_option("--config", options.config_path,
                 "controller YAML, e.g. config/controllers/ball_pd.yaml")
      ->required();
  app.add_option("--domain", options.domain, "DDS domain (default: MAGLEV_DDS_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--rig", options.rig, "rig partition rig/NAME (default: the design rig's name)");
  CLI::Option* fifo = app.add_flag("--sched-fifo", options.realtime.sched_fifo,
                                   "run under SCHED_FIFO (needs CAP_SYS_NICE or an rtprio limit)");
  app.add_option("--priority", options.realtime.fifo_priority, "SCHED_FIFO priority 1..99")
      ->check(CLI::Range(1, 99))
      ->needs(fifo);
  app.add_option("--cpu", options.realtime.cpu, "pin to this CPU")->check(CLI::NonNegativeNumber);
  app.add_flag("--lock-memory", options.realtime.lock_memory, "mlockall current and future pages");
  app.add_option("--loop-channel", options.loop_channel,
                 "auto (default): answer through the plant's loop channel when the plant runs on "
                 "this host (found at start or later), over DDS until then | shm: only through "
                 "the loop channel | dds: only over DDS (a plant on another host)")
      ->check(CLI::IsMember({"auto", "shm", "dds"}));
  app.add_option("--slice-us", options.slice_us,
                 "under SCHED_OTHER, the loop channel's answering thread asks the scheduler for "
                 "this time slice [us] (EEVDF, Linux >= 6.12): its wake-ups then preempt "
                 "CPU-bound threads; 0 leaves the kernel's default (about 3 ms)")
      ->check(CLI::Range(0.0, 100000.0));
  app.add_flag("--check-allocations", options.check_allocations,
               "debug mode: count heap allocations in every track() + step(); one puts the "
               "controller in FAULT (for checking a plugin law against the 10 kHz rules)");
  app.add_flag("--check-config", options.check_config,
               "load the file and build its law (plugins included), print what would run and "
               "exit: 0 if it would, 2 if not; nothing is started on DDS");
  app.add_option("--claim-listen", options.claim_listen_s,
                 "seconds to listen for another process holding this controller id before "
                 "answering (exit 4 if one does)")
      ->check(CLI::Range(0.0, 60.0));
  CLI11_PARSE(app, argc, argv);
  try {
    return run(options);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitRuntime;
  }
}
