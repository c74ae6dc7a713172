// Runs an experiment file on real processes: starts the rig (recorder, supervisor, plant_server,
// controller_nodes), drives it through the supervisor step by step, lands it and stops
// everything, keeping the recording.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include "tools/experiment/experiment_file.h"

namespace maglev::experiment {

struct RunOptions {
  std::filesystem::path bin_dir;  ///< plant_server, controller_node, supervisor, maglev-recorder
  std::filesystem::path out_dir;  ///< logs/ and recordings/ go here
  std::string mode;               ///< lockstep | paced | realtime (the file's unless set)
  int domain = -1;                ///< DDS domain; negative: MAGLEV_DDS_DOMAIN or 0
  std::string operator_name;      ///< recorded with the run
  /// Progress lines ("levitating", "step +0.5 mm at tick 21043"), one per call.
  std::function<void(const std::string&)> say = [](const std::string&) {};
  /// Set (e.g. by SIGINT) to land the object and stop at the next chance.
  const std::atomic<bool>* interrupted = nullptr;
};

struct RunResult {
  bool completed = false;           ///< every step ran and the rig landed
  std::string failure;              ///< why not, with the step's line
  std::filesystem::path recording;  ///< empty if none was written
  /// Each labelled step's plant tick: for a request, the tick the supervisor had seen when it
  /// accepted it (the change itself lands on a later tick, found in the recording); for a hold
  /// or settle, the tick it ended on.
  std::map<std::string, std::uint64_t> label_seq;
  std::string clock_mode;  ///< what the plant ran
};

/// Runs `experiment` (already checked) and returns what happened. Never leaves a process
/// running: on a failure or an interruption the object is landed if it floats, then every
/// process is stopped (SIGINT, then SIGKILL after 10 s), the recorder last.
RunResult run_experiment(const ExperimentFile& experiment, const CheckedExperiment& checked,
                         const RunOptions& options);

}  // namespace maglev::experiment
