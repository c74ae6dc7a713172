// Two or more runs side by side, aligned on an event: does the new run agree with the baseline?
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "tools/review/recording.h"

namespace maglev::review {

/// Where runs are put on a common time axis: the first reference step (the default), the first
/// LEVITATE tick, the first controller switch, the first trip, or the first recorded tick.
enum class AlignOn { kStep, kLevitate, kSwitch, kTrip, kStart };

/// A signal agrees at a point when |b − a| ≤ max(abs, rel·|a|) (the Simulation Data Inspector's
/// rule), with a the baseline (the first run) and b the other run at the same aligned time.
struct Tolerance {
  double abs = 0.0;
  double rel = 0.0;
};

/// The signals compared, by base name (each channel c is "<name>_<c>"), with their default
/// tolerances: what two lockstep runs of the same controller may differ by (tools/review/
/// README.md says how they were chosen).
std::map<std::string, Tolerance> default_tolerances();

struct CompareOptions {
  AlignOn align = AlignOn::kStep;
  /// Added to the aligned time of run i+1 (seconds; positive: that run's event counts as later).
  std::vector<double> offsets_s;
  /// The compared window, in aligned time: from `pre_s` before the event to `window_s` after it
  /// (0: to the end the runs have in common). What precedes the event differs between runs
  /// whose requests came at other instants, so by default it is left out.
  double pre_s = 0.0;
  double window_s = 0.0;
  std::map<std::string, Tolerance> tolerances = default_tolerances();
  /// A step metric agrees when |b − a| ≤ max(its floor, metric_rel·|a|).
  double metric_rel = 0.05;
};

/// What one run is, as the comparison prints it: figures of the first step at or after the
/// alignment event, of the compared window, of the loop, and the trips.
struct RunFigures {
  std::string path, rig, clock_mode;
  std::vector<std::string> controllers;  // active in the compared window, in order of use
  double align_t_s = 0.0;                // plant time of the alignment event
  double offset_s = 0.0;                 // --offset of this run: its zero is align_t_s + offset_s
  bool has_step = false;
  double settling_time_s = 0.0, overshoot_fraction = 0.0, rise_time_s = 0.0,
         steady_state_error_m = 0.0;
  double rms_gap_error_m = 0.0;  // over the compared window, channel 0
  double peak_current_a = 0.0, peak_voltage_v = 0.0;
  std::uint64_t deadline_misses = 0;
  double round_trip_p50_us = 0.0, round_trip_p99_us = 0.0;
  std::vector<std::string> trips;
};

struct SignalComparison {
  std::string name;  // e.g. "gap_m_0"
  Tolerance tolerance;
  std::size_t points = 0;
  std::size_t outside = 0;  // points beyond the tolerance
  double max_abs_diff = 0.0;
  double max_rel_diff = 0.0;
  double worst_at_s = 0.0;  // aligned time of the largest violation (or difference)
  bool pass = true;
};

struct MetricComparison {
  std::string name;  // e.g. "settling_time_s"
  double a = 0.0, b = 0.0;
  bool pass = true;
};

struct MetadataDifference {
  std::string record, key;  // e.g. "software", "version"
  std::string a, b;         // values, or "<n bytes, fnv1a …>" for long texts
};

/// One run against the baseline.
struct RunComparison {
  double window_start_s = 0.0, window_end_s = 0.0;  // aligned time, common to both
  std::vector<SignalComparison> signals;
  std::vector<MetricComparison> metrics;
  std::vector<MetadataDifference> metadata;
  bool agree = true;
};

struct Comparison {
  std::string align;  // what the runs were aligned on
  std::vector<RunFigures> runs;
  std::vector<RunComparison> against_baseline;  // runs[1..] against runs[0]
  bool agree = true;
};

/// Throws NotARecording for runs that cannot be compared: fewer than two, different rigs or
/// channel counts, or a run without the event to align on.
Comparison compare_runs(const std::vector<Recording>& runs, const CompareOptions& options);
/// The same over runs held elsewhere (the gateway's cache of loaded recordings): a long run is
/// hundreds of MB decoded, too much to copy into a vector for one comparison.
Comparison compare_runs(const std::vector<const Recording*>& runs, const CompareOptions& options);

std::string format_comparison_text(const Comparison& comparison);
std::string format_comparison_json(const Comparison& comparison);
/// Gap and voltage of every run over the aligned time, events (steps, switches, trips) marked.
std::string comparison_svg(const std::vector<Recording>& runs, const Comparison& comparison,
                           int width_px = 1000, int height_px = 560);

/// "step", "levitate", "switch", "trip", "start"; throws std::invalid_argument otherwise.
AlignOn parse_align(const std::string& text);
/// "gap=1e-6" or "voltage=0.05,0.01" (abs[,rel]) into `tolerances`; throws
/// std::invalid_argument naming the text otherwise.
void parse_tolerance(const std::string& text, std::map<std::string, Tolerance>& tolerances);

}  // namespace maglev::review
