// maglev-recorder: records a rig's experiment to MCAP in a process of its own, so that a
// supervisor crash and what follows it are recorded (supervisor config `recorder: process`).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <map>
#include <vector>

#include "supervisor/config.h"
#include "supervisor/recorder_node.h"
#include "transport/loop_clock.h"
#include "transport/thread_guard.h"

namespace {

#ifndef MAGLEV_VERSION
#define MAGLEV_VERSION "unknown"
#endif

std::string host_and_pid() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return std::string(host) + ":" + std::to_string(getpid());
}

int run(const std::string& config_path, int domain, const std::string& rig,
        const std::string& recordings_dir, const std::map<std::string, std::string>& experiment) {
  auto config = maglev::supervisor::load_supervisor_config(config_path);
  if (!rig.empty()) config.rig = rig;
  if (!recordings_dir.empty()) config.recordings_dir = recordings_dir;
  maglev::transport::ParticipantConfig participant;
  participant.domain_id = domain;
  participant.rig = config.rig;
  participant.name = "maglev-recorder";

  maglev::supervisor::RecorderNodeOptions options;
  options.recording.directory = config.recordings_dir;
  options.recording.rig = config.rig;
  options.recording.software_name = "maglev-hil maglev-recorder";
  options.recording.software_version = MAGLEV_VERSION;
  options.recording.supervisor_config_path = config.source_path;
  options.recording.supervisor_config_text = config.source_text;
  options.recording.experiment = experiment;
  options.recording.record_every_tick = config.record_every_tick;
  options.origin = host_and_pid();
  options.started_wall_ns = maglev::transport::wall_clock_ns();

  const sigset_t signals = maglev::transport::block_stop_signals();

  std::atomic<bool> dds_thread_died{false};
  maglev::transport::install_thread_guard(
      {.process = "maglev-recorder",
       .consequence = "maglev-recorder exits (status 3); the supervisor sees the recorder lost; "
                      "`maglev-review recover` restores the recording's index",
       .failed = &dds_thread_died});

  maglev::supervisor::RecorderNode node(std::move(options), participant);
  const int signal = maglev::transport::wait_for_stop_signal(
      signals, dds_thread_died, "maglev-recorder", 3, maglev::transport::return_free_heap_pages);
  spdlog::info("signal {}: closing the recording", signal);
  const auto summary = node.shutdown();
  if (!summary.path.empty()) std::cout << "recording: " << summary.path << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("maglev-recorder"));
  maglev::transport::map_large_blocks_individually();  // trace payloads: see loop_clock.h
  CLI::App app{
      "maglev-recorder: records a rig's topics to MCAP until SIGINT/SIGTERM, following the "
      "supervisor's recorder/control"};
  std::string config_path;
  int domain = -1;
  std::string rig, recordings_dir;
  app.add_option("--config", config_path,
                 "the rig's supervisor YAML: rig, recordings_dir, and recorded as metadata")
      ->required();
  app.add_option("--domain", domain, "DDS domain (default: MAGLEV_DDS_DOMAIN or 0)");
  app.add_option("--rig", rig, "rig name (default: the config's rig)");
  app.add_option("--recordings-dir", recordings_dir, "where recordings go (default: the config's)");
  std::string operator_name;
  app.add_option("--operator", operator_name,
                 "who runs the experiment: recorded as the 'experiment' metadata");
  std::vector<std::string> tags;
  app.add_option("--tag", tags, "a tag of the experiment, recorded too (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  CLI11_PARSE(app, argc, argv);
  try {
    std::map<std::string, std::string> experiment;
    if (!operator_name.empty()) experiment["operator"] = operator_name;
    std::string joined;
    for (const auto& tag : tags) joined += (joined.empty() ? "" : ",") + tag;
    if (!joined.empty()) experiment["tags"] = joined;
    return run(config_path, domain, rig, recordings_dir, experiment);
  } catch (const maglev::supervisor::ConfigError& e) {
    std::cerr << "config error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "maglev-recorder: " << e.what() << "\n";
    return 1;
  }
}
