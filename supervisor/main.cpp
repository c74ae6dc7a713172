// supervisor: `run` guards and records a rig; `ctl` talks to a running supervisor.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <map>

#include "supervisor/config.h"
#include "supervisor/supervisor_ctl.h"
#include "supervisor/supervisor_node.h"
#include "transport/loop_clock.h"
#include "transport/thread_guard.h"

namespace {

#ifndef MAGLEV_VERSION
#define MAGLEV_VERSION "unknown"
#endif

int run(const std::string& config_path, int domain, const std::string& rig,
        const std::string& recordings_dir, const std::string& recorder,
        const std::map<std::string, std::string>& experiment) {
  auto config = maglev::supervisor::load_supervisor_config(config_path);
  config.experiment = experiment;
  if (!rig.empty()) config.rig = rig;
  if (!recordings_dir.empty()) config.recordings_dir = recordings_dir;
  if (!recorder.empty()) config.recorder = maglev::supervisor::parse_recorder_placement(recorder);
  maglev::transport::ParticipantConfig participant;
  participant.domain_id = domain;
  participant.rig = config.rig;
  participant.name = "supervisor";

  const sigset_t signals = maglev::transport::block_stop_signals();

  // A Fast DDS thread that dies stops the supervisor: a supervisor that no longer hears the
  // rig must not look alive. The plant's guard lands the object on the lost heartbeat.
  std::atomic<bool> dds_thread_died{false};
  maglev::transport::install_thread_guard(
      {.process = "supervisor",
       .consequence = "the supervisor exits (status 3) and the plant's guard lands on the lost "
                      "heartbeat; `maglev-review recover` restores the recording's index",
       .failed = &dds_thread_died});

  maglev::supervisor::SupervisorNode node(config, participant, MAGLEV_VERSION);
  // A dead DDS thread exits 3 here; the recording's chunks are bounded to 100 ms, so at most
  // that much is lost.
  const int signal = maglev::transport::wait_for_stop_signal(
      signals, dds_thread_died, "supervisor", 3, maglev::transport::return_free_heap_pages);
  spdlog::info("signal {}: shutting down", signal);
  const auto path = node.shutdown(5.0);
  if (!path.empty()) std::cout << "recording: " << path << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("supervisor"));
  maglev::transport::map_large_blocks_individually();  // trace payloads: see loop_clock.h
  CLI::App app{
      "maglev-hil supervisor: safety state machine, trips, switching and recording of a rig"};
  app.require_subcommand(1);

  std::string config_path;
  int domain = -1;
  std::string rig;
  auto* run_cmd = app.add_subcommand("run", "supervise and record a rig until SIGINT/SIGTERM");
  run_cmd->add_option("--config", config_path, "supervisor YAML (e.g. config/supervisor/ball.yaml)")
      ->required();
  run_cmd->add_option("--domain", domain, "DDS domain (default: MAGLEV_DDS_DOMAIN or 0)");
  run_cmd->add_option("--rig", rig, "rig name (default: the config's rig)");
  std::string recordings_dir;
  run_cmd->add_option("--recordings-dir", recordings_dir,
                      "where recordings go (default: the config's)");
  std::string recorder;
  run_cmd
      ->add_option("--recorder", recorder,
                   "who records: 'supervisor' (this process) or 'process' (maglev-recorder, "
                   "which records a supervisor crash too); default: the config's")
      ->check(CLI::IsMember({"supervisor", "process"}));
  std::string operator_name;
  run_cmd->add_option("--operator", operator_name,
                      "who runs the experiment: recorded as the 'experiment' metadata");
  std::vector<std::string> run_tags;
  run_cmd->add_option("--tag", run_tags, "a tag of the experiment, recorded too (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);

  maglev::supervisor::CtlCommand ctl;
  std::string ctl_rig = "ball";
  int ctl_domain = -1;
  auto* ctl_cmd =
      app.add_subcommand("ctl", "send a request to the rig's supervisor and print its answer");
  ctl_cmd->add_option("--domain", ctl_domain, "DDS domain (default: MAGLEV_DDS_DOMAIN or 0)");
  ctl_cmd->add_option("--rig", ctl_rig, "rig name")->capture_default_str();
  ctl_cmd
      ->add_option("--find-timeout", ctl.find_timeout_s,
                   "seconds to look for the rig's supervisor [s] (default 5, 20 under DDS "
                   "Security)")
      ->check(CLI::PositiveNumber);
  ctl_cmd->require_subcommand(1);
  ctl_cmd->fallthrough();
  for (const char* name : {"arm", "levitate", "land", "estop", "reset", "disarm", "status",
                           "start-recording", "stop-recording"}) {
    ctl_cmd->add_subcommand(name, std::string(name) == "status"
                                      ? "print state, active controller and latched trips"
                                      : std::string("request: ") + name);
  }
  auto* activate = ctl_cmd->add_subcommand("activate", "switch to controller ID (live, bumpless)");
  activate->add_option("ID", ctl.argument, "controller id")->required();
  auto* step = ctl_cmd->add_subcommand("step", "reference = operating gap + METRES");
  step->add_option("METRES", ctl.value, "offset from the operating gap [m]")->required();
  auto* note = ctl_cmd->add_subcommand(
      "note", "record TEXT (an operator's note, with optional tags) in the running experiment");
  note->add_option("TEXT", ctl.text, "the note (up to 255 characters with its tags)")->required();
  std::vector<std::string> note_tags;
  note->add_option("--tag", note_tags, "a tag, appended as #TAG (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  auto* wait = ctl_cmd->add_subcommand("wait", "wait until the supervisor is in STATE");
  wait->add_option("STATE", ctl.argument, "IDLE|ARMED|LEVITATING|TRIPPED|LANDING|ESTOP")
      ->required();
  wait->add_option("--timeout", ctl.timeout_s, "seconds [s]")->capture_default_str();
  for (auto* sub : ctl_cmd->get_subcommands([](CLI::App*) { return true; })) sub->fallthrough();

  CLI11_PARSE(app, argc, argv);
  try {
    if (run_cmd->parsed()) {
      std::map<std::string, std::string> experiment;
      if (!operator_name.empty()) experiment["operator"] = operator_name;
      std::string tags;
      for (const auto& tag : run_tags) tags += (tags.empty() ? "" : ",") + tag;
      if (!tags.empty()) experiment["tags"] = tags;
      return run(config_path, domain, rig, recordings_dir, recorder, experiment);
    }
    ctl.command = ctl_cmd->get_subcommands().front()->get_name();
    for (const auto& tag : note_tags) ctl.text += " #" + tag;
    ctl.participant.domain_id = ctl_domain;
    ctl.participant.rig = ctl_rig;
    return maglev::supervisor::run_ctl(ctl);
  } catch (const maglev::supervisor::ConfigError& e) {
    std::cerr << "config error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "supervisor: " << e.what() << "\n";
    return 1;
  }
}
