// maglev-layout: paper 003's magnet-layout GA study (tools/layout/README.md). Wiring only.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "config/config_error.h"
#include "config/flexible_plate_type.h"
#include "config/rig_config.h"
#include "tools/layout/figures.h"
#include "tools/layout/progress.h"
#include "tools/layout/rig_writer.h"
#include "tools/layout/study.h"
#include "tools/layout/study_files.h"

namespace {

namespace fs = std::filesystem;
namespace fp = maglev::core::flexible_plate;
namespace ly = maglev::core::layout;
using namespace maglev::layout_tool;

struct Options {
  std::string rig = std::string(MAGLEV_SOURCE_DIR) + "/config/rigs/flexible_plate.yaml";
  std::string search = "magnets";
  std::string out = "layout";
  std::string write_rig;
  std::string rig_name;
  double rig_weighting = 0.5;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool quiet = false;
  StudyPlan plan = StudyPlan::paper();
  ly::LayoutConstraints constraints;
  // optimise
  double wz = 0.5, wd = -1.0, gap_m = 0.05;
  int run = 0;
  // study
  std::vector<double> weightings_wz, gaps_mm;
};

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void add_common(CLI::App* app, Options& o) {
  app->add_option("--rig", o.rig, "flexible_plate rig: plate, magnet law, reference units")
      ->check(CLI::ExistingFile);
  app->add_option("--search", o.search,
                  "what moves: magnets (the paper: units fixed) | units | both")
      ->check(CLI::IsMember({"magnets", "units", "both"}));
  app->add_option("--seed", o.plan.seed, "study seed (each run's stream also takes W_Z, gap, run)");
  app->add_option("--generations", o.plan.settings.generations, "GA generations (paper: 300)");
  app->add_option("--population", o.plan.settings.population, "GA population (paper: 32)");
  app->add_option("--stall", o.plan.settings.stall_generations,
                  "stop a run when its best J has not changed for N generations (the paper's "
                  "rule with N = 300; 0: run all generations)");
  app->add_option("--mutation", o.plan.settings.mutation_rate,
                  "GA mutation probability per gene (paper: 0.01)");
  app->add_option("--crossover", o.plan.settings.crossover_rate,
                  "GA uniform-crossover probability per pair (paper: 0.9)");
  app->add_option("--threads", o.threads, "runs in parallel (default: all cores)");
  app->add_option("--out", o.out, "directory for runs.csv, history.csv, summary.md and the SVGs");
  app->add_option(
      "--write-rig", o.write_rig,
      "write a flexible_plate rig YAML with the best layout (study: of --rig-weighting)");
  app->add_option("--rig-name", o.rig_name, "rig name of the written rig (default: the base's)");
  app->add_option("--min-unit-force", o.constraints.min_unit_force_n,
                  "least pull each unit must supply [N] (units only pull)");
  app->add_option("--unit-size", o.constraints.unit_half_width_m,
                  "half the unit footprint's side [m] (assumed 0.04)");
  app->add_option("--edge-margin", o.constraints.edge_margin_m,
                  "unit footprint to plate edge, at least [m]");
  app->add_option("--magnet-pitch", o.constraints.magnet_pitch_m,
                  "pitch of the magnet site lattice [m] (>= the 30 mm magnet)");
  app->add_option("--min-spread", o.constraints.min_spread_m,
                  "units' RMS distance from their best-fit line, at least [m]");
  app->add_flag("--quiet", o.quiet, "no progress bar");
}

struct Loaded {
  fp::FlexiblePlatePlantParameters rig;
  std::unique_ptr<fp::PlateGrid> grid;
  std::unique_ptr<ly::LayoutSearchSpace> space;
  double setup_s = 0.0;
};

Loaded load(const Options& o, ly::SearchVariables variables) {
  Loaded l;
  const maglev::config::RigConfig rig = maglev::config::load_rig(o.rig);
  l.rig = rig.plant_as<maglev::config::FlexiblePlatePlantParameters>("flexible_plate").plate;
  l.grid = std::make_unique<fp::PlateGrid>(l.rig.plate);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<fp::PlanePoint> units(l.rig.unit_positions.begin(), l.rig.unit_positions.end());
  l.space = std::make_unique<ly::LayoutSearchSpace>(*l.grid, l.rig.permanent_magnet_law, units,
                                                    o.constraints, variables);
  l.setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return l;
}

// The unit forces of an evaluated layout and the currents that supply them (the unit's law).
void print_units(const fp::FlexiblePlatePlantParameters& rig, const ly::Layout& layout,
                 const ly::LayoutEvaluation& e) {
  const double k = rig.unit.force_constant_n_m2_per_a2();
  const double x1 = rig.unit.operating_gap_m + rig.unit.gap_offset_m;
  for (std::size_t u = 0; u < layout.units_m.size(); ++u) {
    const double force = e.reaction_n[static_cast<Eigen::Index>(u)];
    std::printf("  unit %zu at (%.0f, %.0f) mm carries %.6f N: %.4f A at %.1f mm\n", u + 1,
                1e3 * layout.units_m[u].x_m, 1e3 * layout.units_m[u].y_m, force,
                x1 * std::sqrt(std::max(force, 0.0) / k), 1e3 * rig.unit.operating_gap_m);
  }
  std::printf("  unit forces sum to %.6f N, the magnets pull %.6f N\n", e.reaction_n.sum(),
              e.magnet_force_n);
}

int reference(const Options& o) {
  const Loaded l = load(o, ly::SearchVariables::kMagnets);
  const ly::LayoutObjective& objective = l.space->objective();
  const ly::Layout bare{objective.reference_units_m(), {}, l.rig.permanent_magnet_gap_m};
  const ly::LayoutEvaluation ref = objective.evaluate(bare);
  std::printf("rig %s: plate %g x %g x %g mm, %d nodes, weight %.4f N\n", o.rig.c_str(),
              1e3 * l.rig.plate.length_x_m, 1e3 * l.rig.plate.width_y_m,
              1e3 * l.rig.plate.thickness_m, l.grid->node_count(), l.rig.plate.weight_n());
  std::printf("reference layout (the rig's units, no magnets): J_Z0 = %.6f mm, J_D0 = %.6f mm\n",
              1e3 * ref.measures.mean_abs_m, 1e3 * ref.measures.max_abs_m);
  print_units(l.rig, bare, ref);
  if (!l.rig.permanent_magnets.empty()) {
    const ly::Layout own{bare.units_m, l.rig.permanent_magnets, l.rig.permanent_magnet_gap_m};
    const ly::LayoutEvaluation e = objective.evaluate(own);
    std::printf(
        "the rig's own layout (%zu magnets at %.0f mm): J_Z = %.6f mm (%.4f J_Z0), J_D = "
        "%.6f mm (%.4f J_D0), J(0.5, 0.5) = %.4f\n",
        own.magnets_m.size(), 1e3 * own.magnet_gap_m, 1e3 * e.measures.mean_abs_m,
        e.measures.mean_abs_m / ref.measures.mean_abs_m, 1e3 * e.measures.max_abs_m,
        e.measures.max_abs_m / ref.measures.max_abs_m,
        ly::Weighting{0.5, 0.5}.cost(e.measures, ref.measures));
    print_units(l.rig, own, e);
  }
  for (int mm = 40; mm <= 80; mm += 10) {
    std::printf("magnet law (assumed): F(%d mm) = %.4f N\n", mm,
                objective.law().force_n(mm * 1e-3));
  }
  return 0;
}

int study(Options& o, bool single) {
  const ly::SearchVariables variables = ly::parse_search_variables(o.search);
  StudyPlan& plan = o.plan;
  if (single) {
    plan.weightings = {{o.wz, o.wd < 0 ? 1.0 - o.wz : o.wd}};
    plan.gaps_m = {o.gap_m};
    plan.runs = 1;
    plan.first_run = o.run;
  } else {
    if (!o.weightings_wz.empty()) {
      plan.weightings.clear();
      for (const double wz : o.weightings_wz) plan.weightings.push_back({wz, 1.0 - wz});
    }
    if (!o.gaps_mm.empty()) {
      plan.gaps_m.clear();
      for (const double mm : o.gaps_mm) plan.gaps_m.push_back(mm * 1e-3);
    }
  }
  if (variables == ly::SearchVariables::kUnits && plan.gaps_m.size() > 1) {
    std::fprintf(stderr, "maglev-layout: --search units places no magnets: one gap is enough\n");
    plan.gaps_m.resize(1);
  }
  plan.validate();
  const Loaded l = load(o, variables);
  const ly::LayoutSearchSpace& space = *l.space;
  std::fprintf(stderr,
               "maglev-layout: %s search, %zu weightings x %zu gaps x %d runs = %d runs of %d x "
               "%d on %d threads (set-up %.2f s: plate factored once, %d magnet sites)\n",
               ly::to_string(variables), plan.weightings.size(), plan.gaps_m.size(), plan.runs,
               plan.size(), plan.settings.population, plan.settings.generations, o.threads,
               l.setup_s, space.sites().count());

  StudyProgress progress;
  std::vector<StudyRun> runs;
  ProgressBar bar(stderr, static_cast<long>(plan.size()) * plan.settings.generations, "runs");
  const auto start = std::chrono::steady_clock::now();
  std::exception_ptr failure;
  std::atomic<bool> finished{false};
  std::thread worker([&] {
    try {
      runs = run_study(space, plan, o.threads, &progress);
    } catch (...) {
      failure = std::current_exception();
    }
    finished = true;
  });
  while (!finished) {
    if (!o.quiet) bar.update(progress.generations.load(), progress.runs.load(), plan.size());
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  worker.join();
  if (failure) std::rethrow_exception(failure);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!o.quiet) bar.finish(plan.size());
  long evaluations = 0;
  for (const StudyRun& r : runs) evaluations += r.result.evaluations;

  double worst_check = 0.0;
  const std::vector<LayoutPanel> panels = best_layout_panels(space, plan, runs, worst_check);

  const int busy_threads = std::min(o.threads, plan.size());
  std::ostringstream notes;
  char line[512];
  std::snprintf(line, sizeof line,
                "Timing (not part of the CSVs): %d runs, %ld evaluations in %.1f s wall on %d "
                "threads (%.2f us per evaluation per thread); set-up %.2f s.\n",
                plan.size(), evaluations, wall_s, busy_threads,
                1e6 * wall_s * busy_threads / evaluations, l.setup_s);
  notes << line;
  std::snprintf(line, sizeof line,
                "Check: the best layouts' J re-evaluated on the general path differ by at most "
                "%.1e.\n",
                worst_check);
  notes << line;

  fs::create_directories(o.out);
  const fs::path dir(o.out);
  write_file(dir / "runs.csv", runs_csv(space, runs));
  write_file(dir / "history.csv", history_csv(runs));
  write_file(dir / "summary.md", summary_markdown(space, plan, runs, notes.str()));
  write_file(dir / "layouts.svg",
             layouts_svg(*l.grid, space.constraints(), panels, space.reference().max_abs_m));
  write_file(dir / "convergence.svg", convergence_svg(plan, runs));
  write_file(dir / "measures.svg", measures_svg(space, plan, runs));
  std::printf("J_Z0 = %.6f mm, J_D0 = %.6f mm (reference: the rig's units, no magnets)\n",
              1e3 * space.reference().mean_abs_m, 1e3 * space.reference().max_abs_m);
  std::printf("%s", best_table_text(space, plan, runs).c_str());
  std::printf("%s", notes.str().c_str());
  std::printf(
      "wrote %s/{runs.csv, history.csv, summary.md, layouts.svg, convergence.svg, "
      "measures.svg}\n",
      o.out.c_str());

  if (!o.write_rig.empty()) {
    int w = 0;
    for (std::size_t k = 0; k < plan.weightings.size(); ++k) {
      if (std::abs(plan.weightings[k].mean_weight - o.rig_weighting) <
          std::abs(plan.weightings[w].mean_weight - o.rig_weighting)) {
        w = static_cast<int>(k);
      }
    }
    const int b = best_run_of_weighting(runs, w);
    if (b < 0)
      throw std::runtime_error("no feasible layout for W_Z = " + std::to_string(o.rig_weighting));
    const StudyRun& r = runs[b];
    char header[512];
    std::snprintf(header, sizeof header,
                  "Written by maglev-layout from %s: the best layout of W_Z = %.1f, W_D = %.1f\n"
                  "(%s search, gap %.0f mm, run %d, seed %u): J = %.4f, J_Z = %.4f mm, J_D = %.4f "
                  "mm,\n%zu magnets. Regenerated: edit the base rig or rerun, not this file.",
                  o.rig.c_str(), r.request.weighting.mean_weight, r.request.weighting.max_weight,
                  ly::to_string(variables), 1e3 * r.request.magnet_gap_m, r.run, plan.seed,
                  r.result.cost, 1e3 * r.result.measures.mean_abs_m,
                  1e3 * r.result.measures.max_abs_m, r.result.best_layout.magnets_m.size());
    write_layout_rig(o.rig, r.result.best_layout, header, o.write_rig, o.rig_name);
    std::printf("wrote rig %s (W_Z = %.1f, gap %.0f mm, %zu magnets)\n", o.write_rig.c_str(),
                r.request.weighting.mean_weight, 1e3 * r.request.magnet_gap_m,
                r.result.best_layout.magnets_m.size());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"maglev-layout: paper 003's magnet-layout GA study on the FDM plate"};
  app.require_subcommand(1);
  Options o;
  auto* ref = app.add_subcommand(
      "reference",
      "J_Z0, J_D0 and unit forces of the rig's units, and of its magnets if it has any");
  ref->add_option("--rig", o.rig, "flexible_plate rig")->check(CLI::ExistingFile);
  auto* one = app.add_subcommand("optimise", "one GA run: one weighting, one gap");
  add_common(one, o);
  one->add_option("--wz", o.wz, "W_Z, weight of the mean deflection (W_D = 1 - W_Z)");
  one->add_option("--wd", o.wd, "W_D, weight of the maximum deflection (default 1 - W_Z)");
  one->add_option("--gap", o.gap_m, "magnet gap [m] (paper: 0.04 ... 0.08)");
  one->add_option("--run", o.run, "run number (its seed as in the study)");
  auto* all = app.add_subcommand("study", "the paper's study: 7 weightings x 9 gaps x 10 runs");
  add_common(all, o);
  all->add_option("--runs", o.plan.runs, "runs per weighting and gap (paper: 10)");
  all->add_option("--weightings", o.weightings_wz,
                  "W_Z values (default Table 1: 0 .1 .3 .5 .7 .9 1)");
  all->add_option("--gaps-mm", o.gaps_mm, "magnet gaps [mm] (default 40 45 ... 80)");
  all->add_option("--rig-weighting", o.rig_weighting,
                  "W_Z whose best layout --write-rig writes (paper: 0.5 levitated best)");
  CLI11_PARSE(app, argc, argv);
  try {
    if (ref->parsed()) return reference(o);
    return study(o, one->parsed());
  } catch (const maglev::config::ConfigError& e) {
    std::fprintf(stderr, "maglev-layout: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "maglev-layout: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "maglev-layout: %s\n", e.what());
    return 1;
  }
}
