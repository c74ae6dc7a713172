// maglev-review: summarise, export, plot, list and recover recordings. Wiring only.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <fstream>
#include <iostream>
#include <optional>

#include "tools/review/compare.h"
#include "tools/review/foxglove_layout.h"
#include "tools/review/recording.h"
#include "tools/review/recording_index.h"
#include "tools/review/recover.h"
#include "tools/review/sensitivity.h"
#include "tools/review/summary.h"
#include "tools/review/svg_plot.h"

int main(int argc, char** argv) {
  using namespace maglev::review;
  CLI::App app{"maglev-review: look at maglev-hil recordings (MCAP)"};
  app.require_subcommand(1);
  std::string file, output;
  bool json = false;
  auto* summary =
      app.add_subcommand("summary", "step figures, switches, loop timing, losses, trips");
  summary->add_option("file", file, "recording (.mcap)")->required();
  summary->add_flag("--json", json, "machine-readable output");
  auto* csv = app.add_subcommand("export", "plant trace as CSV (one row per tick)");
  csv->add_option("file", file, "recording (.mcap)")->required();
  csv->add_option("-o,--output", output, "CSV file (default: stdout)");
  auto* plot = app.add_subcommand("plot", "SVG plot of gap, reference and voltage");
  plot->add_option("file", file, "recording (.mcap)")->required();
  plot->add_option("-o,--output", output, "SVG file")->required();
  auto* recover = app.add_subcommand(
      "recover", "write a valid, indexed MCAP file from a truncated one (a crashed recorder's)");
  recover->add_option("input", file, "recording (.mcap), complete or not")->required();
  recover->add_option("output", output, "new recording (.mcap)")->required();
  std::string dir;
  auto* list = app.add_subcommand(
      "list",
      "a table of the recordings in a directory: rig, start, duration, controllers, "
      "steps, switches, trips, lost samples");
  list->add_option("dir", dir, "directory of recordings (searched recursively)")->required();
  list->add_flag("--json", json, "machine-readable output");
  std::vector<std::string> files;
  std::string align = "step", compare_plot;
  std::vector<double> offsets;
  std::vector<std::string> tolerances;
  double window_s = 0.0, metric_rel = 0.05;
  auto* compare = app.add_subcommand(
      "compare",
      "runs side by side, aligned on an event: step figures, loop, trips, the difference of the "
      "traces within tolerances and the metadata; exit 0 if they agree, 1 if not, 2 on bad input");
  compare->add_option("files", files, "baseline recording, then one or more to compare with it")
      ->required()
      ->expected(2, 64);
  compare->add_option("--align", align, "step (default), levitate, switch, trip or start");
  compare
      ->add_option("--offset", offsets,
                   "seconds added to the aligned time of the 2nd, 3rd, … run (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  double pre_s = 0.0;
  compare->add_option("--window", window_s,
                      "compare this many seconds after the event (default: all the runs share)");
  compare->add_option("--pre", pre_s, "also compare this many seconds before the event");
  compare
      ->add_option("--tol", tolerances,
                   "SIGNAL=ABS[,REL] per signal: gap, reference, current, voltage (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  compare->add_option("--metric-rel", metric_rel,
                      "relative tolerance of the step metrics (default 0.05)");
  compare->add_option("--plot", compare_plot, "also write an SVG overlay of the runs");
  compare->add_flag("--json", json, "machine-readable output");
  auto* layout = app.add_subcommand(
      "layout",
      "a Foxglove/Lichtblick layout for a recording's rig and controllers (Import layout)");
  layout->add_option("file", file, "recording (.mcap)")->required();
  layout->add_option("-o,--output", output, "layout JSON file (default: stdout)");
  std::string rig_path, controller_path;
  int sens_channel = -1;
  double settle_s = 0.5, tolerance_pct = 0.0;
  auto* sensitivity = app.add_subcommand(
      "sensitivity",
      "ISO 14839-3 input sensitivity S = V/D from a run under a multisine injection scenario: "
      "table, |S|max, zone; with --rig and --controller the model's prediction beside it");
  sensitivity->add_option("file", file, "recording (.mcap)")->required();
  sensitivity->add_option("--channel", sens_channel,
                          "channel whose coil voltage V is (default: the injected one)");
  sensitivity->add_option("-o,--output", output, "SVG of |S| in dB with the zone limits");
  sensitivity->add_option("--rig", rig_path, "rig file for the model (config/rigs/...)");
  sensitivity->add_option("--controller", controller_path,
                          "controller file for the model (config/controllers/...)");
  sensitivity->add_option("--settle", settle_s,
                          "seconds of the steady stretch skipped as settling (default 0.5)");
  sensitivity->add_option("--tolerance", tolerance_pct,
                          "with a model: exit 1 if |S|max differs by more than this many % or "
                          "the zone differs");
  CLI11_PARSE(app, argc, argv);
  try {
    if (layout->parsed()) {
      const std::string text = foxglove_layout_json(layout_subject_of(file));
      if (output.empty()) {
        std::cout << text;
      } else if (!(std::ofstream(output) << text)) {
        throw std::runtime_error("cannot write " + output);
      }
      return 0;
    }
    if (compare->parsed()) {
      CompareOptions options;
      try {
        options.align = parse_align(align);
        for (const auto& t : tolerances) parse_tolerance(t, options.tolerances);
      } catch (const std::invalid_argument& e) {
        throw NotARecording(e.what());
      }
      options.offsets_s = offsets;
      options.window_s = window_s;
      options.pre_s = pre_s;
      options.metric_rel = metric_rel;
      std::vector<Recording> runs;
      for (const auto& f : files) runs.push_back(load_recording(f));
      const Comparison c = compare_runs(runs, options);
      if (!compare_plot.empty()) {
        const std::string svg = comparison_svg(runs, c);
        std::ofstream(compare_plot) << svg;
      }
      std::cout << (json ? format_comparison_json(c) : format_comparison_text(c));
      return c.agree ? 0 : 1;
    }
    if (list->parsed()) {
      const bool tty = isatty(STDERR_FILENO) != 0;
      const auto entries =
          index_directory(dir, [tty](std::size_t done, std::size_t total, const std::string& name) {
            // Progress on stderr, so that stdout stays the table (or the JSON).
            std::cerr << (tty ? "\r\033[K" : "") << "reading " << done + 1 << "/" << total << " "
                      << name << (tty ? "" : "\n") << std::flush;
          });
      if (tty && !entries.empty()) std::cerr << "\r\033[K" << std::flush;
      std::cout << (json ? format_index_json(entries) : format_index_text(entries));
      return 0;
    }
    if (recover->parsed()) {
      const RecoveryReport r = recover_recording(file, output);
      std::cout << output << ": " << r.messages << " messages on " << r.channels << " channels, "
                << r.metadata_records << " metadata records, "
                << static_cast<double>(r.last_log_time_ns - r.first_log_time_ns) * 1e-9
                << " s of log time, from " << r.input_bytes << " bytes of "
                << (r.had_footer ? "a complete file" : "a file without footer (read by scan)");
      if (r.attachments_skipped != 0) {
        std::cout << "; " << r.attachments_skipped << " attachment(s) not copied";
      }
      std::cout << "\n";
      return 0;
    }
    const Recording recording = load_recording(file);
    if (recording.recovered) {
      std::cerr << "maglev-review: " << file
                << " has no valid footer (crashed recorder?); read by scan\n";
    }
    if (summary->parsed()) {
      const Summary s = summarise(recording);
      std::cout << (json ? format_json(s) : format_text(s));
      return 0;
    }
    if (sensitivity->parsed()) {
      if (rig_path.empty() != controller_path.empty()) {
        throw NotARecording("--rig and --controller go together (the model needs both)");
      }
      SensitivityOptions options;
      if (sens_channel >= 0) options.channel = sens_channel;
      options.settle_s = settle_s;
      SensitivityEstimate estimate;
      try {
        estimate = estimate_sensitivity(recording, options);
      } catch (const std::runtime_error& e) {
        // No injection, no steady stretch: this file cannot answer, like a file that is not a
        // recording (exit 2, nothing written), unlike a model that disagrees (exit 1).
        throw NotARecording(file + ": " + e.what());
      }
      if (!rig_path.empty() && estimate.channel != estimate.injected_channel) {
        throw NotARecording(
            "--channel " + std::to_string(estimate.channel) +
            " is a cross term (the injection is at channel " +
            std::to_string(estimate.injected_channel) +
            "); the model predicts the injected channel's S only: drop --rig/--controller");
      }
      std::optional<SensitivityPrediction> model;
      if (!rig_path.empty()) {
        const auto rig = maglev::config::load_rig(rig_path);
        model = predict_sensitivity(rig, maglev::config::load_controller(controller_path),
                                    estimate.injected_channel, estimate.frequency_hz,
                                    estimate.frequency_hz.front() / 2.0);
      }
      const SensitivityPrediction* prediction = model ? &*model : nullptr;
      if (!output.empty()) {
        const std::string svg = sensitivity_svg(estimate, prediction);
        if (!(std::ofstream(output) << svg)) throw std::runtime_error("cannot write " + output);
      }
      std::cout << sensitivity_report(estimate, prediction);
      if (model && tolerance_pct > 0.0) {
        const double diff = 100.0 * std::abs(estimate.peak - model->margins.peak_sensitivity) /
                            model->margins.peak_sensitivity;
        return diff <= tolerance_pct && estimate.zone == model->margins.zone ? 0 : 1;
      }
      return 0;
    }
    if (plot->parsed()) {
      const std::string svg = plot_svg(recording);  // before the file exists: nothing on failure
      std::ofstream(output) << svg;
      std::cout << output << "\n";
      return 0;
    }
    std::ofstream file_out;
    if (!output.empty()) file_out.open(output);
    std::ostream& out = output.empty() ? std::cout : file_out;
    const PlantSeries& p = recording.plant;
    out << "seq,t_s";
    for (int c = 0; c < p.channel_count; ++c) {
      out << ",gap_m_" << c << ",reference_m_" << c << ",coil_current_a_" << c
          << ",applied_voltage_v_" << c;
    }
    out << ",active_controller,plant_mode,flags\n";
    out.precision(9);
    for (std::size_t i = 0; i < p.size(); ++i) {
      out << p.seq[i] << "," << p.t_s[i];
      for (int c = 0; c < p.channel_count; ++c) {
        out << "," << p.gap(i, c) << "," << p.reference(i, c) << "," << p.current(i, c) << ","
            << p.voltage(i, c);
      }
      out << "," << recording.controller_name(p.active_key[i]) << "," << p.plant_mode[i] << ","
          << p.flags[i] << "\n";
    }
    return 0;
  } catch (const NotARecording& e) {
    std::cerr << "maglev-review: " << e.what() << "\n";
    return 2;  // bad input: nothing was written
  } catch (const std::exception& e) {
    std::cerr << "maglev-review: " << e.what() << "\n";
    return 1;
  }
}
