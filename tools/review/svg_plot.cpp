#include "tools/review/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

namespace maglev::review {

namespace {

struct Panel {
  double x0, y0, w, h;  // pixels
  double t_min, t_max, v_min, v_max;
  double px(double t) const { return x0 + (t - t_min) / (t_max - t_min) * w; }
  double py(double v) const { return y0 + h - (v - v_min) / (v_max - v_min) * h; }
};

void range_of(const std::vector<double>& v, int stride, double& lo, double& hi) {
  lo = 1e300;
  hi = -1e300;
  for (std::size_t i = 0; i < v.size(); i += static_cast<std::size_t>(stride)) {
    lo = std::min(lo, v[i]);
    hi = std::max(hi, v[i]);
  }
  if (!(hi > lo)) {
    lo -= 1.0;
    hi += 1.0;
  }
  const double pad = 0.08 * (hi - lo);
  lo -= pad;
  hi += pad;
}

// Min/max per pixel column keeps every spike visible however long the run.
void polyline(std::ostringstream& out, const Panel& p, const PlantSeries& s,
              const std::vector<double>& v, double scale, const char* colour) {
  const int columns = static_cast<int>(p.w);
  std::vector<double> lo(columns, 1e300), hi(columns, -1e300);
  for (std::size_t i = 0; i < s.size(); ++i) {
    int c = static_cast<int>((s.t_s[i] - p.t_min) / (p.t_max - p.t_min) * (columns - 1));
    c = std::clamp(c, 0, columns - 1);
    const double value = v[i * static_cast<std::size_t>(s.channel_count)] * scale;
    lo[c] = std::min(lo[c], value);
    hi[c] = std::max(hi[c], value);
  }
  out << "<polyline fill='none' stroke='" << colour << "' stroke-width='1.2' points='";
  for (int c = 0; c < columns; ++c) {
    if (lo[c] > hi[c]) continue;
    out << p.x0 + c << "," << p.py(lo[c]) << " ";
    if (hi[c] != lo[c]) out << p.x0 + c << "," << p.py(hi[c]) << " ";
  }
  out << "'/>\n";
}

void axes(std::ostringstream& out, const Panel& p, const std::string& label) {
  out << "<rect x='" << p.x0 << "' y='" << p.y0 << "' width='" << p.w << "' height='" << p.h
      << "' fill='none' stroke='#444'/>\n";
  for (int i = 0; i <= 4; ++i) {
    const double v = p.v_min + (p.v_max - p.v_min) * i / 4.0;
    const double y = p.py(v);
    out << "<line x1='" << p.x0 << "' x2='" << p.x0 + p.w << "' y1='" << y << "' y2='" << y
        << "' stroke='#ddd'/>\n<text x='" << p.x0 - 6 << "' y='" << y + 4
        << "' font-size='11' text-anchor='end'>" << std::round(v * 1000) / 1000 << "</text>\n";
  }
  out << "<text x='" << p.x0 - 48 << "' y='" << p.y0 + p.h / 2
      << "' font-size='12' transform='rotate(-90 " << p.x0 - 48 << "," << p.y0 + p.h / 2
      << ")' text-anchor='middle'>" << label << "</text>\n";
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
  Panel upper{left, top, width_px - left - right, panel_h, s.t_s.front(), s.t_s.back(), 0, 1};
  Panel lower = upper;
  lower.y0 = top + panel_h + gap;
  double lo, hi, lo2, hi2;
  range_of(s.gap_m, s.channel_count, lo, hi);
  range_of(s.reference_m, s.channel_count, lo2, hi2);
  upper.v_min = std::min(lo, lo2) * 1e3;
  upper.v_max = std::max(hi, hi2) * 1e3;
  range_of(s.applied_voltage_v, s.channel_count, lower.v_min, lower.v_max);

  out << "<text x='" << left << "' y='22' font-size='14'>"
      << (r.info ? std::string(r.info->rig()) : "rig") << " — " << r.path << "</text>\n";
  axes(out, upper, "gap [mm]");
  axes(out, lower, "voltage [V]");
  polyline(out, upper, s, s.reference_m, 1e3, "#999");
  polyline(out, upper, s, s.gap_m, 1e3, "#1f77b4");
  polyline(out, lower, s, s.applied_voltage_v, 1.0, "#d62728");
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
