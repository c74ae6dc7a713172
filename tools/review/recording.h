// A maglev-hil MCAP recording decoded into time series and event lists.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "transport/wire_types.h"

namespace maglev::review {

/// Every plant tick of a recording (from plant/trace, which is lossless), one entry per
/// tick, channel c at index [tick * channel_count + c] for the per-channel series.
struct PlantSeries {
  int channel_count = 0;
  std::vector<std::uint64_t> seq;
  std::vector<double> t_s;
  std::vector<double> gap_m, reference_m, coil_current_a, applied_voltage_v;
  std::vector<std::uint32_t> active_key, plant_mode, flags;

  std::size_t size() const { return seq.size(); }
  double gap(std::size_t tick, int c = 0) const { return gap_m[tick * channel_count + c]; }
  double reference(std::size_t tick, int c = 0) const {
    return reference_m[tick * channel_count + c];
  }
  double current(std::size_t tick, int c = 0) const {
    return coil_current_a[tick * channel_count + c];
  }
  double voltage(std::size_t tick, int c = 0) const {
    return applied_voltage_v[tick * channel_count + c];
  }
};

/// A recording as the review tool sees it. Loading checks the sequence continuity of
/// the plant trace: `missing_samples` counts seqs absent between the first and last
/// recorded tick (0 for a sound run), `reported_dropped` what the plant itself reported.
struct Recording {
  std::string path;
  bool recovered = false;  // no valid footer: read by linear scan (crashed recorder)
  std::uint64_t first_log_ns = 0, last_log_ns = 0;  // wall time (ns since 1970) of the messages
  std::optional<transport::wire::PlantInfo> info;
  PlantSeries plant;
  std::uint64_t seq_gaps = 0;
  std::uint64_t missing_samples = 0;
  std::uint64_t duplicate_samples = 0;
  std::uint64_t reported_dropped = 0;
  std::vector<transport::wire::SupervisorEvent> events;
  std::vector<transport::wire::LoopStats> stats;
  std::vector<transport::wire::SupervisorState> states;
  std::map<std::uint32_t, std::string> controller_ids;  // key → id (from controller/status)
  std::map<std::uint32_t, std::uint64_t> controller_commands;  // key → commands traced
  std::map<std::string, std::map<std::string, std::string>> metadata;

  /// Controller id for a key, or "none"/"0x…" when unknown.
  std::string controller_name(std::uint32_t key) const;
};

/// Input the review tool cannot take as a maglev-hil recording: a missing or empty file, one
/// that is not MCAP, another program's MCAP. Its text is one line naming the file; the command
/// line prints it and exits 2, having written nothing.
struct NotARecording : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Reads and decodes `path`; throws NotARecording for bad input (above) and std::runtime_error
/// naming the file for a recording that is damaged beyond what a scan can read.
Recording load_recording(const std::string& path);

}  // namespace maglev::review
