// An experiment's results: each report row of its file measured on the recording and set
// next to the paper's value, as a table (text, Markdown, JSON) and SVG figures.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tools/experiment/experiment_file.h"
#include "tools/review/recording.h"

namespace maglev::experiment {

struct ReportRow {
  const ReportItem* item = nullptr;
  bool measured = false;
  std::string why_not;               ///< when not measured (e.g. the step never settled)
  double ours = 0.0;                 ///< in the row's printed unit (item->unit)
  std::optional<double> difference;  ///< ours − paper
  std::optional<bool> within;        ///< |difference| ≤ tolerance, when a tolerance is given
  std::optional<double> reference;   ///< the paper's value, or the model's (sensitivity rows)
  std::string note;                  ///< e.g. the ISO 14839-3 zones of a sensitivity row
};

struct ExperimentReport {
  std::vector<ReportRow> rows;
  std::uint64_t samples = 0, missing_samples = 0;
  std::vector<std::string> trips;
  /// No row outside its tolerance, every row measured, no sample lost, no trip.
  bool passed = true;
  /// Figures the rows make besides the file's plots (|S| over frequency): file name → SVG.
  std::map<std::string, std::string> figures;
};

/// Measures every row of `experiment.report` on `recording`, anchored at the labelled ticks.
/// A step row takes the first reference step recorded at or after its label's tick and ends
/// the response at the next labelled step or landing; a window row averages over
/// [label + after_s, label + after_s + for_s) of plant time; a sensitivity row estimates S on
/// the longest clean stretch of whole multisine periods and, with `model`, predicts it for that
/// controller on the experiment's rig.
ExperimentReport measure(const ExperimentFile& experiment, const review::Recording& recording,
                         const std::map<std::string, std::uint64_t>& label_seq);

std::string format_text(const ExperimentFile& experiment, const ExperimentReport& report);
/// The table as Markdown, for experiments/README.md and the output directory.
std::string format_markdown(const ExperimentFile& experiment, const ExperimentReport& report,
                            const std::string& clock_mode);
std::string format_json(const ExperimentFile& experiment, const ExperimentReport& report,
                        const std::string& recording_path, const std::string& clock_mode);

/// One of the file's plots: its signals over the window, one panel per signal, channels in
/// colours, the labelled ticks as markers. Returns the SVG document.
std::string plot(const PlotSpec& spec, const review::Recording& recording,
                 const std::map<std::string, std::uint64_t>& label_seq);

}  // namespace maglev::experiment
