#include "tools/layout/study_files.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace maglev::layout_tool {

namespace {

std::string number(double v, const char* format = "%.17g") {
  char text[64];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

std::string points(const std::vector<core::flexible_plate::PlanePoint>& p) {
  std::string out;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (k > 0) out += ';';
    out += number(p[k].x_m, "%.6g") + ":" + number(p[k].y_m, "%.6g");
  }
  return out;
}

double magnet_pull_n(const ly::LayoutSearchSpace& space, const ly::SearchResult& r) {
  return space.objective().grid().parameters().weight_n() - r.reaction_n.sum();
}

}  // namespace

std::string runs_csv(const ly::LayoutSearchSpace& space, const std::vector<StudyRun>& runs) {
  std::ostringstream out;
  out << "weighting,w_z,w_d,gap_m,run,seed,j,j_z_m,j_d_m,j_z_ratio,j_d_ratio,feasible,"
         "magnet_count,magnet_pull_n,min_unit_force_n,unit_forces_n,units_m,magnets_m,"
         "evaluations,generations\n";
  const ly::DeflectionMeasures& ref = space.reference();
  for (const StudyRun& r : runs) {
    const ly::SearchResult& s = r.result;
    std::string seed, forces;
    for (std::size_t k = 0; k < r.request.seed.size(); ++k) {
      seed += (k ? ":" : "") + std::to_string(r.request.seed[k]);
    }
    for (Eigen::Index k = 0; k < s.reaction_n.size(); ++k) {
      forces += (k ? ";" : "") + number(s.reaction_n[k], "%.10g");
    }
    out << (r.weighting + 1) << ',' << number(r.request.weighting.mean_weight, "%.6g") << ','
        << number(r.request.weighting.max_weight, "%.6g") << ','
        << number(r.request.magnet_gap_m, "%.6g") << ',' << r.run << ',' << seed << ','
        << number(s.cost) << ',' << number(s.measures.mean_abs_m) << ','
        << number(s.measures.max_abs_m) << ',' << number(s.measures.mean_abs_m / ref.mean_abs_m)
        << ',' << number(s.measures.max_abs_m / ref.max_abs_m) << ',' << (s.feasible ? 1 : 0) << ','
        << s.best_layout.magnets_m.size() << ',' << number(magnet_pull_n(space, s), "%.10g") << ','
        << number(s.reaction_n.size() ? s.reaction_n.minCoeff() : 0.0, "%.10g") << ',' << forces
        << ',' << points(s.best_layout.units_m) << ',' << points(s.best_layout.magnets_m) << ','
        << s.evaluations << ',' << s.generations_run << '\n';
  }
  return out.str();
}

std::string history_csv(const std::vector<StudyRun>& runs) {
  std::ostringstream out;
  std::size_t longest = 0;
  for (const StudyRun& r : runs) {
    longest = std::max(longest, r.result.best_cost_per_generation.size());
  }
  out << "weighting,w_z,gap_m,run";
  for (std::size_t g = 0; g < longest; ++g) out << ",g" << g;
  out << '\n';
  for (const StudyRun& r : runs) {
    out << (r.weighting + 1) << ',' << number(r.request.weighting.mean_weight, "%.6g") << ','
        << number(r.request.magnet_gap_m, "%.6g") << ',' << r.run;
    for (const double j : r.result.best_cost_per_generation) out << ',' << number(j, "%.10g");
    out << '\n';
  }
  return out.str();
}

std::string best_table_text(const ly::LayoutSearchSpace& space, const StudyPlan& plan,
                            const std::vector<StudyRun>& runs) {
  std::ostringstream out;
  out << "pattern  W_Z  W_D  gap_mm       J  J_Z/J_Z0  J_D/J_D0  J_Z_mm  J_D_mm  magnets  "
         "pull_N  min_unit_N\n";
  for (int w = 0; w < static_cast<int>(plan.weightings.size()); ++w) {
    const int b = best_run_of_weighting(runs, w);
    char line[256];
    if (b < 0) {
      std::snprintf(line, sizeof line, "%7d %4.1f %4.1f  (no feasible layout)\n", (w + 1),
                    plan.weightings[w].mean_weight, plan.weightings[w].max_weight);
    } else {
      const ly::SearchResult& s = runs[b].result;
      std::snprintf(line, sizeof line,
                    "%7d %4.1f %4.1f %7.0f %7.4f %9.4f %9.4f %7.3f %7.3f %8zu %7.3f %11.3f\n",
                    (w + 1), plan.weightings[w].mean_weight, plan.weightings[w].max_weight,
                    1e3 * runs[b].request.magnet_gap_m, s.cost,
                    s.measures.mean_abs_m / space.reference().mean_abs_m,
                    s.measures.max_abs_m / space.reference().max_abs_m, 1e3 * s.measures.mean_abs_m,
                    1e3 * s.measures.max_abs_m, s.best_layout.magnets_m.size(),
                    magnet_pull_n(space, s), s.reaction_n.minCoeff());
    }
    out << line;
  }
  return out.str();
}

std::string summary_markdown(const ly::LayoutSearchSpace& space, const StudyPlan& plan,
                             const std::vector<StudyRun>& runs, const std::string& notes) {
  std::ostringstream out;
  const ly::DeflectionMeasures& ref = space.reference();
  out << "# Paper 003 layout study\n\n"
      << "Search: " << ly::to_string(space.variables()) << "; " << plan.weightings.size()
      << " weightings x " << plan.gaps_m.size() << " gaps x " << plan.runs << " runs, GA "
      << plan.settings.population << " x " << plan.settings.generations << " generations (seed "
      << plan.seed << ").\n\n"
      << "Reference (the rig's units, no magnets): J_Z0 = " << number(1e3 * ref.mean_abs_m, "%.4f")
      << " mm, J_D0 = " << number(1e3 * ref.max_abs_m, "%.4f") << " mm.\n\n"
      << "## Best layout per weighting (lowest J over its gaps and runs)\n\n"
      << "| pattern | W_Z | W_D | gap [mm] | J | J_Z/J_Z0 | J_D/J_D0 | J_Z [mm] | J_D [mm] | "
         "magnets | magnet pull [N] | least unit force [N] | mean J of its gap's runs |\n"
      << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (int w = 0; w < static_cast<int>(plan.weightings.size()); ++w) {
    const int b = best_run_of_weighting(runs, w);
    out << "| " << (w + 1) << " | " << number(plan.weightings[w].mean_weight, "%.1f") << " | "
        << number(plan.weightings[w].max_weight, "%.1f") << " | ";
    if (b < 0) {
      out << "no feasible layout | | | | | | | | | |\n";
      continue;
    }
    const ly::SearchResult& s = runs[b].result;
    double mean = 0.0;
    int count = 0;
    for (const StudyRun& r : runs) {
      if (r.weighting == w && r.gap == runs[b].gap) {
        mean += r.result.cost;
        ++count;
      }
    }
    out << number(1e3 * runs[b].request.magnet_gap_m, "%.0f") << " | " << number(s.cost, "%.4f")
        << " | " << number(s.measures.mean_abs_m / ref.mean_abs_m, "%.4f") << " | "
        << number(s.measures.max_abs_m / ref.max_abs_m, "%.4f") << " | "
        << number(1e3 * s.measures.mean_abs_m, "%.3f") << " | "
        << number(1e3 * s.measures.max_abs_m, "%.3f") << " | " << s.best_layout.magnets_m.size()
        << " | " << number(magnet_pull_n(space, s), "%.3f") << " | "
        << number(s.reaction_n.minCoeff(), "%.3f") << " | " << number(mean / count, "%.4f")
        << " |\n";
  }
  out << "\n## Best J per weighting and gap (over its runs)\n\n| pattern |";
  for (const double g : plan.gaps_m) out << ' ' << number(1e3 * g, "%.0f") << " mm |";
  out << "\n|---:|";
  for (std::size_t g = 0; g < plan.gaps_m.size(); ++g) out << "---:|";
  out << '\n';
  for (int w = 0; w < static_cast<int>(plan.weightings.size()); ++w) {
    out << "| " << (w + 1) << " |";
    for (int g = 0; g < static_cast<int>(plan.gaps_m.size()); ++g) {
      double best = INFINITY;
      int magnets = 0;
      for (const StudyRun& r : runs) {
        if (r.weighting == w && r.gap == g && r.result.feasible && r.result.cost < best) {
          best = r.result.cost;
          magnets = static_cast<int>(r.result.best_layout.magnets_m.size());
        }
      }
      out << ' '
          << (std::isfinite(best) ? number(best, "%.4f") + " (" + std::to_string(magnets) + ")"
                                  : "—")
          << " |";
    }
    out << '\n';
  }
  out << "\n(in brackets: the number of magnets of that best layout)\n\n" << notes;
  return out.str();
}

}  // namespace maglev::layout_tool
