// maglev-experiment: check and run scripted experiments (tools/experiment/README.md). Wiring only.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <ctime>
#include <fstream>
#include <iostream>

#include "config/config_error.h"
#include "tools/experiment/experiment_file.h"
#include "tools/experiment/report.h"
#include "tools/experiment/runner.h"
#include "tools/review/recording.h"

namespace {

std::atomic<bool> g_interrupted{false};

std::filesystem::path own_directory() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::current_path() : exe.parent_path();
}

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%d-%H%M%S", std::localtime(&now));
  return text;
}

void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

int main(int argc, char** argv) {
  using namespace maglev::experiment;
  CLI::App app{
      "maglev-experiment: run a scripted, recorded experiment and compare it with the paper"};
  app.require_subcommand(1);
  std::vector<std::string> files;
  auto* check = app.add_subcommand(
      "check", "load every file an experiment names and walk its sequence; start nothing");
  check->add_option("FILE", files, "experiment YAML file(s)")->required()->check(CLI::ExistingFile);
  std::string file, mode, out_dir, operator_name;
  int domain = -1;
  auto* run = app.add_subcommand(
      "run", "start the rig, drive the sequence, land, stop, then report and plot");
  run->add_option("FILE", file, "experiment YAML file")->required()->check(CLI::ExistingFile);
  run->add_option("--mode", mode, "plant clock: lockstep | paced | realtime (default: the file's)")
      ->check(CLI::IsMember({"lockstep", "paced", "realtime"}));
  run->add_option("--out", out_dir,
                  "output directory: logs/, recordings/, report.md, report.json, *.svg "
                  "(default: runs/NAME-TIME)");
  run->add_option("--domain", domain, "DDS domain (default: MAGLEV_DDS_DOMAIN or 0)");
  run->add_option("--operator", operator_name, "who runs it (recorded)");
  CLI11_PARSE(app, argc, argv);

  try {
    if (*check) {
      for (const auto& f : files) {
        const auto experiment = load_experiment(f);
        const auto checked = check_experiment(experiment);
        std::cout << f << ": ok — rig '" << checked.rig_name << "' (" << checked.channel_count
                  << " channels), " << checked.controller_ids.size() << " controller(s), "
                  << experiment.sequence.size() << " steps, " << experiment.report.size()
                  << " report rows\n";
        for (const auto& w : checked.warnings) std::cout << "  warning: " << w << "\n";
      }
      return 0;
    }
    const auto experiment = load_experiment(file);
    const auto checked = check_experiment(experiment);
    for (const auto& w : checked.warnings) std::cout << "[experiment] warning: " << w << "\n";
    RunOptions options;
    options.bin_dir = own_directory();
    options.out_dir = out_dir.empty()
                          ? std::filesystem::path("runs") / (experiment.name + "-" + timestamp())
                          : std::filesystem::path(out_dir);
    options.mode = mode;
    options.domain = domain;
    options.operator_name = operator_name;
    options.say = [](const std::string& line) {
      std::cout << "[experiment] " << line << std::endl;
    };
    options.interrupted = &g_interrupted;
    std::signal(SIGINT, [](int) { g_interrupted = true; });
    std::signal(SIGTERM, [](int) { g_interrupted = true; });
    std::cout << "[experiment] " << experiment.name << " (paper " << experiment.paper
              << ") on rig '" << checked.rig_name << "', output in " << options.out_dir.string()
              << std::endl;
    const auto result = run_experiment(experiment, checked, options);
    if (result.recording.empty()) {
      std::cerr << "maglev-experiment: no recording was written (logs in "
                << (options.out_dir / "logs").string() << ")\n";
      return 1;
    }
    std::cout << "[experiment] recording: " << result.recording.string() << std::endl;
    const auto recording = maglev::review::load_recording(result.recording.string());
    const auto report = measure(experiment, recording, result.label_seq);
    // What the plant says it ran (an attached rig's mode is its own, not the file's).
    const std::string clock_mode =
        recording.info ? recording.info->mode().to_string() : result.clock_mode;
    std::cout << format_text(experiment, report);
    write_file(options.out_dir / "report.md", format_markdown(experiment, report, clock_mode));
    write_file(options.out_dir / "report.json",
               format_json(experiment, report, result.recording.string(), clock_mode));
    for (const auto& [name, svg] : report.figures) {
      write_file(options.out_dir / name, svg);
      std::cout << "[experiment] plot: " << (options.out_dir / name).string() << "\n";
    }
    for (const auto& spec : experiment.plots) {
      write_file(options.out_dir / spec.file, plot(spec, recording, result.label_seq));
      std::cout << "[experiment] plot: " << (options.out_dir / spec.file).string() << "\n";
    }
    if (!result.completed) {
      std::cerr << "maglev-experiment: the run did not complete: " << result.failure << "\n";
      return 1;
    }
    return report.passed ? 0 : 3;
  } catch (const maglev::config::ConfigError& e) {
    std::cerr << "maglev-experiment: " << e.what() << "\n(nothing was started)\n";
    return 2;
  } catch (const maglev::review::NotARecording& e) {
    std::cerr << "maglev-experiment: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "maglev-experiment: " << e.what() << "\n";
    return 1;
  }
}
