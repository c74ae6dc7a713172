// Experiment files: which rig, scenario and controllers to run, the sequence to drive them
// through, and what to measure against the paper — read strictly and checked whole before any
// process starts or any coil is energised.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "config/config_error.h"

namespace maglev::experiment {

/// One step of the sequence. Plant time is the simulated (or rig) time of the plant's ticks,
/// not wall time: a lockstep plant runs as fast as its controllers answer, so every duration
/// of the sequence is counted in ticks.
struct SequenceStep {
  enum class Kind {
    kLevitate,  ///< request levitation and wait for LEVITATING
    kLand,      ///< request landing and wait for the touchdown (IDLE or ARMED)
    kStep,      ///< reference = operating gap + offset_m
    kActivate,  ///< live switch to `controller`
    kHold,      ///< wait for_s of plant time, or until plant time until_plant_s
    kSettle,    ///< wait until |gap − reference| ≤ band_m on every channel for for_s
    kNote,      ///< an operator's note into the recording
  };
  Kind kind = Kind::kHold;
  int line = 0;                         ///< in the experiment file, for messages
  std::string label;                    ///< names the step's tick for the report (optional)
  double offset_m = 0.0;                ///< kStep
  std::string controller;               ///< kActivate: controller id
  double for_s = 0.0;                   ///< kHold, kSettle [s of plant time]
  std::optional<double> until_plant_s;  ///< kHold: absolute plant time [s]
  double band_m = 0.0;                  ///< kSettle [m]
  double timeout_s = 10.0;              ///< kLevitate, kLand, kSettle: wall-clock bound [s]
  std::string text;                     ///< kNote
};

/// One figure of the report: measured on the recording, printed next to the paper's value.
struct ReportItem {
  enum class Source { kStep, kSwitch, kWindow, kSensitivity };
  enum class Statistic { kMean, kStd, kPeakToPeak, kAmplitude, kRms };
  std::string name;  ///< what the row says
  int line = 0;
  Source source = Source::kWindow;
  std::string label;  ///< the sequence step it refers to
  /// kStep: settling_time_s | overshoot_pct | rise_time_s | steady_state_error_m;
  /// kSwitch: voltage_jump_v; kWindow: the signal, gap_m | gap_error_m | coil_current_a |
  /// applied_voltage_v; kSensitivity: peak_sensitivity | peak_frequency_hz.
  std::string quantity;
  int channel = 0;
  Statistic statistic = Statistic::kMean;  ///< kWindow
  double after_s = 0.0;                    ///< kWindow: start, plant time after the label's tick
  double for_s = 0.0;                      ///< kWindow: length [s]
  double frequency_hz = 0.0;               ///< kAmplitude: the line measured [Hz]
  double band_fraction = 0.02;             ///< kStep: the settling band (2 %)
  std::optional<double> paper;             ///< the paper's value, in the row's unit
  std::optional<double> tolerance;         ///< |ours − paper| allowed; absent: informational
  std::optional<double> tolerance_pct;     ///< the same as a percentage of |paper|
  /// kSensitivity: the controller (id) whose loop the model predicts; the prediction then
  /// stands in the paper's column (the papers print no sensitivity), and its zone must match.
  std::string model_controller;
  std::string paper_source;  ///< where in the paper (figure, table, text)
  std::string unit;          ///< derived from quantity/statistic
  double scale = 1.0;        ///< SI value × scale = printed value (e.g. mm)
};

/// A figure of the run: signals over a window around a labelled tick.
struct PlotSpec {
  std::string file;  ///< SVG file name in the output directory
  std::string title;
  std::string label;  ///< anchor; empty: the whole levitation
  double before_s = 0.0, for_s = 0.0;
  std::vector<std::string> signals;  ///< gap_m | coil_current_a | applied_voltage_v
  std::vector<int> channels;
  int line = 0;
};

struct ExperimentFile {
  std::filesystem::path path;
  std::string yaml_text;
  std::string name;
  std::string paper;
  std::string description;
  std::filesystem::path rig_path;  ///< resolved against the file's directory
  std::filesystem::path supervisor_path;
  std::optional<std::filesystem::path> scenario_path;
  std::string mode = "lockstep";  ///< lockstep | paced | realtime
  std::vector<std::filesystem::path> controller_paths;
  bool attach = false;  ///< the rig already runs: start nothing, drive it
  std::vector<SequenceStep> sequence;
  std::vector<ReportItem> report;
  std::vector<PlotSpec> plots;
};

/// Parses an experiment file's text (see tools/experiment/README.md for the schema); throws
/// config::ConfigError naming file, line and key. Does not look at the files it names.
ExperimentFile parse_experiment(const std::string& yaml_text, const std::filesystem::path& file);

/// What check_experiment() learnt from the files the experiment names.
struct CheckedExperiment {
  std::string rig_name;
  int channel_count = 0;
  double sample_period_s = 0.0;
  std::vector<std::string> controller_ids;  ///< in the order of the file
  std::vector<std::string> warnings;        ///< the controllers' (e.g. an unstable pole)
};

/// Loads everything the experiment names — the rig, the supervisor config, the scenario for
/// that rig, every controller file built on its design rig (so a design that fails (A1)–(A4)
/// fails here) — and walks the sequence through the supervisor's states: a step that cannot
/// happen where it stands (a reference step before levitation, a switch to a controller that
/// is not started, a label used twice, a report naming a label that does not exist) is a
/// ConfigError at its line, before anything is energised.
CheckedExperiment check_experiment(const ExperimentFile& experiment);

/// Reads, parses and checks a file.
ExperimentFile load_experiment(const std::filesystem::path& path);

}  // namespace maglev::experiment
