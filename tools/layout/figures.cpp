#include "tools/layout/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "tools/review/svg_panel.h"

namespace maglev::layout_tool {

namespace fp = core::flexible_plate;

namespace {

// Eight colours that stay apart on white (one per weighting).
const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

std::string fixed(double v, int decimals) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

// Red for sag (down), blue for lift (up), white for flat; t in [-1, 1].
std::string shade(double t) {
  t = std::clamp(t, -1.0, 1.0);
  const int fade = static_cast<int>(std::lround(255.0 * (1.0 - std::abs(t))));
  char text[16];
  if (t >= 0) {
    std::snprintf(text, sizeof text, "#ff%02x%02x", fade, fade);
  } else {
    std::snprintf(text, sizeof text, "#%02x%02xff", fade, fade);
  }
  return text;
}

std::string svg_header(int width, int height) {
  std::ostringstream out;
  out << "<svg xmlns='http://www.w3.org/2000/svg' width='" << width << "' height='" << height
      << "' viewBox='0 0 " << width << ' ' << height
      << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
  return out.str();
}

}  // namespace

std::string layouts_svg(const fp::PlateGrid& grid, const ly::LayoutConstraints& constraints,
                        const std::vector<LayoutPanel>& panels, double shade_limit_m) {
  const double length = grid.parameters().length_x_m, width = grid.parameters().width_y_m;
  constexpr double kScale = 400.0;  // px per metre: the plate is 320 x 240 px
  constexpr int kColumns = 4;
  const double pw = length * kScale, ph = width * kScale;
  const double cell_w = pw + 40, cell_h = ph + 80;
  const int rows = static_cast<int>((panels.size() + kColumns - 1) / kColumns);
  const int total_w = static_cast<int>(kColumns * cell_w + 20);
  const int total_h = static_cast<int>(rows * cell_h + 60);
  std::ostringstream out;
  out << svg_header(total_w, total_h) << "<text x='20' y='24' font-size='15'>Magnet layouts and "
      << "static deflection (red: down, blue: up; full colour = " << fixed(1e3 * shade_limit_m, 2)
      << " mm). Units: grey squares, magnets: black squares.</text>\n";
  const double cell_m = 0.02;  // shade cells of 20 mm, the field read bilinearly at their centres
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const LayoutPanel& panel = panels[p];
    const double x0 = 20 + static_cast<double>(p % kColumns) * cell_w;
    const double y0 = 50 + static_cast<double>(p / kColumns) * cell_h;
    // The plate in the paper's view: x to the right, y up.
    const auto px = [&](double x) { return x0 + x * kScale; };
    const auto py = [&](double y) { return y0 + ph - y * kScale; };
    out << "<text x='" << x0 << "' y='" << y0 - 8 << "' font-size='13'>" << panel.title
        << "</text>\n";
    if (panel.deflection_m.size() == grid.node_count()) {
      for (double y = 0; y < width - 1e-9; y += cell_m) {
        for (double x = 0; x < length - 1e-9; x += cell_m) {
          const double w = grid.stencil({x + cell_m / 2, y + cell_m / 2}).read(panel.deflection_m);
          out << "<rect x='" << fixed(px(x), 1) << "' y='" << fixed(py(y + cell_m), 1)
              << "' width='" << fixed(cell_m * kScale + 0.3, 1) << "' height='"
              << fixed(cell_m * kScale + 0.3, 1) << "' fill='" << shade(w / shade_limit_m)
              << "'/>\n";
        }
      }
    }
    out << "<rect x='" << x0 << "' y='" << y0 << "' width='" << pw << "' height='" << ph
        << "' fill='none' stroke='#222'/>\n";
    const double uh = constraints.unit_half_width_m, mh = constraints.magnet_half_width_m;
    for (std::size_t u = 0; u < panel.layout.units_m.size(); ++u) {
      const fp::PlanePoint& c = panel.layout.units_m[u];
      out << "<rect x='" << fixed(px(c.x_m - uh), 1) << "' y='" << fixed(py(c.y_m + uh), 1)
          << "' width='" << fixed(2 * uh * kScale, 1) << "' height='" << fixed(2 * uh * kScale, 1)
          << "' fill='#999' fill-opacity='0.8' stroke='#333'/>\n<text x='" << fixed(px(c.x_m), 1)
          << "' y='" << fixed(py(c.y_m) + 4, 1) << "' font-size='11' text-anchor='middle'>" << u + 1
          << "</text>\n";
    }
    for (const fp::PlanePoint& c : panel.layout.magnets_m) {
      out << "<rect x='" << fixed(px(c.x_m - mh), 1) << "' y='" << fixed(py(c.y_m + mh), 1)
          << "' width='" << fixed(2 * mh * kScale, 1) << "' height='" << fixed(2 * mh * kScale, 1)
          << "' fill='#111'/>\n";
    }
    // The caption's lines (split at '\n') under the plate.
    std::istringstream lines(panel.caption);
    double line_y = y0 + ph + 18;
    for (std::string line; std::getline(lines, line); line_y += 16) {
      out << "<text x='" << x0 << "' y='" << line_y << "' font-size='12'>" << line << "</text>\n";
    }
  }
  out << "</svg>\n";
  return out.str();
}

std::vector<LayoutPanel> best_layout_panels(const ly::LayoutSearchSpace& space,
                                            const StudyPlan& plan,
                                            const std::vector<StudyRun>& runs,
                                            double& worst_check) {
  // The best layouts, re-evaluated on the general path (one back-substitution each) for the
  // figures and as a check of the fast path's J.
  std::vector<LayoutPanel> panels;
  worst_check = 0.0;
  const ly::LayoutObjective& objective = space.objective();
  for (std::size_t w = 0; w < plan.weightings.size(); ++w) {
    const int b = best_run_of_weighting(runs, static_cast<int>(w));
    if (b < 0) continue;
    const ly::SearchResult& s = runs[b].result;
    const ly::LayoutEvaluation e = objective.evaluate(s.best_layout);
    worst_check = std::max(
        worst_check, std::abs(plan.weightings[w].cost(e.measures, space.reference()) - s.cost));
    char title[128], caption[256];
    std::snprintf(title, sizeof title, "W_Z = %.1f, W_D = %.1f: gap %.0f mm, %zu magnets",
                  plan.weightings[w].mean_weight, plan.weightings[w].max_weight,
                  1e3 * runs[b].request.magnet_gap_m, s.best_layout.magnets_m.size());
    std::snprintf(caption, sizeof caption,
                  "J = %.3f, magnets pull %.2f N of the plate's %.2f N\nJ_Z = %.3f mm (%.3f J_Z0)  "
                  "J_D = %.3f mm (%.3f J_D0)",
                  s.cost, e.magnet_force_n, objective.grid().parameters().weight_n(),
                  1e3 * s.measures.mean_abs_m, s.measures.mean_abs_m / space.reference().mean_abs_m,
                  1e3 * s.measures.max_abs_m, s.measures.max_abs_m / space.reference().max_abs_m);
    panels.push_back({title, caption, s.best_layout, e.deflection_m});
  }
  {
    const ly::LayoutEvaluation ref = objective.evaluate({objective.reference_units_m(), {}, 0.05});
    char caption[128];
    std::snprintf(caption, sizeof caption, "J = 1  J_Z0 = %.2f mm  J_D0 = %.2f mm",
                  1e3 * ref.measures.mean_abs_m, 1e3 * ref.measures.max_abs_m);
    panels.push_back({"reference: units only (paper Fig. 3)",
                      caption,
                      {objective.reference_units_m(), {}, 0.05},
                      ref.deflection_m});
  }

  return panels;
}

std::string convergence_svg(const StudyPlan& plan, const std::vector<StudyRun>& runs) {
  constexpr int kWidth = 900, kHeight = 480;
  review::SvgPanel panel{70, 40, 640, 380, 0, 1, 0, 1};
  double lo = 1.0, hi = 1.0;
  std::vector<int> best(plan.weightings.size(), -1);
  for (std::size_t w = 0; w < plan.weightings.size(); ++w) {
    best[w] = best_run_of_weighting(runs, static_cast<int>(w));
    if (best[w] < 0) continue;
    panel.t_max = std::max(
        panel.t_max, static_cast<double>(runs[best[w]].result.best_cost_per_generation.size() - 1));
    for (const double j : runs[best[w]].result.best_cost_per_generation) {
      if (std::isfinite(j)) {
        lo = std::min(lo, j);
        hi = std::max(hi, j);
      }
    }
  }
  review::pad_range(lo, hi);
  panel.v_min = lo;
  panel.v_max = hi;
  std::ostringstream out;
  out << svg_header(kWidth, kHeight) << "<text x='70' y='24' font-size='15'>Best J over "
      << "generations, best run of each weighting (paper 003 GA)</text>\n";
  review::svg_axes(out, panel, "J (reference layout = 1)");
  out << "<text x='" << panel.x0 + panel.w / 2 << "' y='" << panel.y0 + panel.h + 32
      << "' font-size='12' text-anchor='middle'>generation</text>\n";
  for (int k = 0; k <= 6; ++k) {
    const double g = std::round(panel.t_max * k / 6.0);
    out << "<text x='" << panel.px(g) << "' y='" << panel.y0 + panel.h + 14
        << "' font-size='10' text-anchor='middle'>" << g << "</text>\n";
  }
  const double ref_y = panel.py(1.0);
  out << "<line x1='" << panel.x0 << "' x2='" << panel.x0 + panel.w << "' y1='" << ref_y << "' y2='"
      << ref_y << "' stroke='#000' stroke-dasharray='4 3'/>\n";
  for (std::size_t w = 0; w < plan.weightings.size(); ++w) {
    if (best[w] < 0) continue;
    const std::vector<double>& history = runs[best[w]].result.best_cost_per_generation;
    const char* colour = kColours[w % 8];
    review::svg_trace(
        out, panel, history.size(),
        [&](std::size_t i, double& t, double& v) {
          t = static_cast<double>(i);
          v = history[i];
          return std::isfinite(v);
        },
        colour);
    const double ly = panel.y0 + 16 + 18 * static_cast<double>(w);
    out << "<line x1='730' x2='755' y1='" << ly << "' y2='" << ly << "' stroke='" << colour
        << "' stroke-width='2'/>\n<text x='760' y='" << ly + 4
        << "' font-size='12'>W_Z = " << fixed(plan.weightings[w].mean_weight, 1) << ", "
        << fixed(1e3 * runs[best[w]].request.magnet_gap_m, 0) << " mm</text>\n";
  }
  out << "</svg>\n";
  return out.str();
}

std::string measures_svg(const ly::LayoutSearchSpace& space, const StudyPlan& plan,
                         const std::vector<StudyRun>& runs) {
  constexpr int kWidth = 760, kHeight = 460;
  review::SvgPanel panel{70, 40, 520, 360, 0, 1, 0, 1};
  struct Point {
    double wz, jz, jd, j;
  };
  std::vector<Point> points;
  double lo = 1.0, hi = 0.0;
  for (std::size_t w = 0; w < plan.weightings.size(); ++w) {
    const int b = best_run_of_weighting(runs, static_cast<int>(w));
    if (b < 0) continue;
    const ly::SearchResult& s = runs[b].result;
    points.push_back({plan.weightings[w].mean_weight,
                      s.measures.mean_abs_m / space.reference().mean_abs_m,
                      s.measures.max_abs_m / space.reference().max_abs_m, s.cost});
    for (const double v : {points.back().jz, points.back().jd, points.back().j}) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  lo = std::min(lo, 0.0);
  review::pad_range(lo, hi);
  panel.v_min = lo;
  panel.v_max = hi;
  panel.t_min = -0.05;
  panel.t_max = 1.05;
  std::ostringstream out;
  out << svg_header(kWidth, kHeight) << "<text x='70' y='24' font-size='15'>Best layout per "
      << "weighting: mean and maximum deflection against the reference, and J</text>\n";
  review::svg_axes(out, panel, "ratio to the reference layout");
  out << "<text x='" << panel.x0 + panel.w / 2 << "' y='" << panel.y0 + panel.h + 32
      << "' font-size='12' text-anchor='middle'>W_Z (weight of the mean deflection)</text>\n";
  for (const Point& p : points) {
    out << "<text x='" << panel.px(p.wz) << "' y='" << panel.y0 + panel.h + 14
        << "' font-size='10' text-anchor='middle'>" << fixed(p.wz, 1) << "</text>\n";
  }
  const struct {
    const char* name;
    double Point::*member;
    const char* colour;
  } series[] = {{"J_Z / J_Z0", &Point::jz, kColours[0]},
                {"J_D / J_D0", &Point::jd, kColours[1]},
                {"J", &Point::j, kColours[3]}};
  for (std::size_t k = 0; k < 3; ++k) {
    out << "<polyline fill='none' stroke='" << series[k].colour << "' stroke-width='1.5' points='";
    for (const Point& p : points)
      out << panel.px(p.wz) << ',' << panel.py(p.*series[k].member) << ' ';
    out << "'/>\n";
    for (const Point& p : points) {
      out << "<circle cx='" << panel.px(p.wz) << "' cy='" << panel.py(p.*series[k].member)
          << "' r='3.5' fill='" << series[k].colour << "'/>\n";
    }
    const double ly = panel.y0 + 16 + 20 * static_cast<double>(k);
    out << "<line x1='610' x2='635' y1='" << ly << "' y2='" << ly << "' stroke='"
        << series[k].colour << "' stroke-width='2'/>\n<text x='640' y='" << ly + 4
        << "' font-size='12'>" << series[k].name << "</text>\n";
  }
  out << "</svg>\n";
  return out.str();
}

}  // namespace maglev::layout_tool
