// The figures of a run that an experimenter wants first: steps, switches, loop timing,
// losses and trips.
#pragma once

#include <string>
#include <vector>

#include "tools/review/recording.h"
#include "tools/review/step_metrics.h"

namespace maglev::review {

struct StepReport {
  std::uint64_t seq = 0;  // tick at which the reference jumped
  double t_s = 0.0;
  double from_m = 0.0, to_m = 0.0;
  std::string controller;  // active during the step
  StepMetrics metrics;
};

struct SwitchReport {
  std::uint64_t seq = 0;  // first tick driven by the new controller
  std::string from, to;
  double voltage_jump_v = 0.0;  // |u_N − u_{N−1}|
  bool contiguous = true;       // ticks N−1 and N both recorded, no seq skipped
};

struct LoopReport {
  std::uint64_t ticks = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t guard_engagements = 0;
  std::uint64_t commands_ignored = 0;
  std::uint64_t trace_dropped = 0;
  double round_trip_p50_us = 0.0;  // median of the 10 Hz windows' p50
  double round_trip_p99_us = 0.0;  // worst window's p99
  double round_trip_max_us = 0.0;
  double lateness_max_us = 0.0;
};

struct Summary {
  std::string path;
  std::string rig;
  std::string clock_mode;  // realtime | lockstep | paced (PlantInfo.mode)
  std::string scenario;    // the scenario the simulated rig ran (PlantInfo), empty if none
  double duration_s = 0.0;
  std::uint64_t samples = 0;
  std::uint64_t missing_samples = 0;
  std::uint64_t seq_gaps = 0;
  std::vector<StepReport> steps;
  std::vector<SwitchReport> switches;
  LoopReport loop;
  std::vector<std::string> trips;
  std::vector<std::string> notes;  // the operator's notes (supervisor ctl note), "who: text"
  std::string operator_name;       // "experiment" metadata (supervisor run --operator)
  std::string tags;
  std::string software;  // "software" metadata: the recording program and its version (git)
};

/// Detects reference steps (a jump of more than 5 µm in one tick while levitating) and
/// controller switches in the plant trace and measures them.
Summary summarise(const Recording& recording);

std::string format_text(const Summary& summary);
std::string format_json(const Summary& summary);
/// The loop's figures alone as a JSON object (the "loop" member of format_json()'s), for
/// other tools that describe a run (the dashboard gateway's recording metadata).
std::string format_loop_json(const LoopReport& loop);

}  // namespace maglev::review
