#include "tools/review/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "tools/review/svg_panel.h"

namespace maglev::review {

namespace {

void range_of(const std::vector<double>& v, int stride, double& lo, double& hi) {
  lo = 1e300;
  hi = -1e300;
  for (std::size_t i = 0; i < v.size(); i += static_cast<std::size_t>(stride)) {
    lo = std::min(lo, v[i]);
    hi = std::max(hi, v[i]);
  }
  pad_range(lo, hi);
}

// Channel 0 of `v` against plant time, scaled.
void trace(std::ostringstream& out, const SvgPanel& p, const PlantSeries& s,
           const std::vector<double>& v, double scale, const char* colour) {
  svg_trace(
      out, p, s.size(),
      [&](std::size_t i, double& t, double& value) {
        t = s.t_s[i];
        value = v[i * static_cast<std::size_t>(s.channel_count)] * scale;
        return true;
      },
      colour);
}

}  // namespace

std::string plot_svg(const Recording& r, int width_px, int height_px) {
  std::ostringstream out;
  out << "<svg xmlns='http://www.w3.org/2000/svg' width='" << width_px << "' height='" << height_px
      << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
  const PlantSeries& s = r.plant;
  if (s.size() < 2) {
    out << "<text x='20' y='40'>no plant samples in " << r.path << "</text></svg>\n";
    return out.str();
  }
  const double left = 80, right = 20, top = 40, gap = 40;
  const double panel_h = (height_px - top - gap - 40) / 2.0;
  SvgPanel upper{left, top, width_px - left - right, panel_h, s.t_s.front(), s.t_s.back(), 0, 1};
  SvgPanel lower = upper;
  lower.y0 = top + panel_h + gap;
  double lo, hi, lo2, hi2;
  range_of(s.gap_m, s.channel_count, lo, hi);
  range_of(s.reference_m, s.channel_count, lo2, hi2);
  upper.v_min = std::min(lo, lo2) * 1e3;
  upper.v_max = std::max(hi, hi2) * 1e3;
  range_of(s.applied_voltage_v, s.channel_count, lower.v_min, lower.v_max);

  out << "<text x='" << left << "' y='22' font-size='14'>"
      << (r.info ? std::string(r.info->rig()) : "rig") << " — " << r.path << "</text>\n";
  svg_axes(out, upper, "gap [mm]");
  svg_axes(out, lower, "voltage [V]");
  trace(out, upper, s, s.reference_m, 1e3, "#999");
  trace(out, upper, s, s.gap_m, 1e3, "#1f77b4");
  trace(out, lower, s, s.applied_voltage_v, 1.0, "#d62728");
  // Switch markers, labelled with the controller taking over.
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (s.active_key[i] == s.active_key[i - 1] || s.active_key[i] == 0) continue;
    const double x = upper.px(s.t_s[i]);
    out << "<line x1='" << x << "' x2='" << x << "' y1='" << upper.y0 << "' y2='"
        << lower.y0 + lower.h << "' stroke='#2ca02c' stroke-dasharray='4 3'/>\n<text x='" << x + 3
        << "' y='" << upper.y0 + 12 << "' font-size='11' fill='#2ca02c'>"
        << r.controller_name(s.active_key[i]) << "</text>\n";
  }
  for (int i = 0; i <= 5; ++i) {
    const double t = upper.t_min + (upper.t_max - upper.t_min) * i / 5.0;
    out << "<text x='" << lower.px(t) << "' y='" << lower.y0 + lower.h + 16
        << "' font-size='11' text-anchor='middle'>" << std::round(t * 100) / 100 << " s</text>\n";
  }
  out << "<text x='" << left + 10 << "' y='" << top + panel_h - 8
      << "' font-size='11'><tspan fill='#1f77b4'>gap</tspan>  <tspan fill='#999'>reference</tspan>"
         "  <tspan fill='#2ca02c'>controller switch</tspan></text>\n</svg>\n";
  return out.str();
}

}  // namespace maglev::review
