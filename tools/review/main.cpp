// maglev-review: summarise, export, plot and recover recordings. Wiring only.
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>

#include "tools/review/recording.h"
#include "tools/review/recover.h"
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
  summary->add_option("file", file, "recording (.mcap)")->required()->check(CLI::ExistingFile);
  summary->add_flag("--json", json, "machine-readable output");
  auto* csv = app.add_subcommand("export", "plant trace as CSV (one row per tick)");
  csv->add_option("file", file, "recording (.mcap)")->required()->check(CLI::ExistingFile);
  csv->add_option("-o,--output", output, "CSV file (default: stdout)");
  auto* plot = app.add_subcommand("plot", "SVG plot of gap, reference and voltage");
  plot->add_option("file", file, "recording (.mcap)")->required()->check(CLI::ExistingFile);
  plot->add_option("-o,--output", output, "SVG file")->required();
  auto* recover = app.add_subcommand(
      "recover", "write a valid, indexed MCAP file from a truncated one (a crashed recorder's)");
  recover->add_option("input", file, "recording (.mcap), complete or not")
      ->required()
      ->check(CLI::ExistingFile);
  recover->add_option("output", output, "new recording (.mcap)")->required();
  CLI11_PARSE(app, argc, argv);
  try {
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
    if (plot->parsed()) {
      std::ofstream(output) << plot_svg(recording);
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
  } catch (const std::exception& e) {
    std::cerr << "maglev-review: " << e.what() << "\n";
    return 1;
  }
}
