#include "tools/review/svg_panel.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace maglev::review {

void pad_range(double& lo, double& hi) {
  if (!(hi > lo)) {
    lo -= 1.0;
    hi += 1.0;
  }
  const double pad = 0.08 * (hi - lo);
  lo -= pad;
  hi += pad;
}

void svg_axes(std::ostream& out, const SvgPanel& p, const std::string& label) {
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

void svg_trace(std::ostream& out, const SvgPanel& p, std::size_t n,
               const std::function<bool(std::size_t, double&, double&)>& point,
               const std::string& colour, const std::string& attributes) {
  const int columns = std::max(1, static_cast<int>(p.w));
  std::vector<double> lo(static_cast<std::size_t>(columns), 1e300),
      hi(static_cast<std::size_t>(columns), -1e300);
  for (std::size_t i = 0; i < n; ++i) {
    double t = 0, v = 0;
    if (!point(i, t, v)) continue;
    const auto c = static_cast<std::size_t>(std::clamp(
        static_cast<int>((t - p.t_min) / (p.t_max - p.t_min) * (columns - 1)), 0, columns - 1));
    lo[c] = std::min(lo[c], v);
    hi[c] = std::max(hi[c], v);
  }
  out << "<polyline fill='none' stroke='" << colour << "' stroke-width='1.2'"
      << (attributes.empty() ? "" : " ") << attributes << " points='";
  for (std::size_t c = 0; c < lo.size(); ++c) {
    if (lo[c] > hi[c]) continue;
    out << p.x0 + static_cast<double>(c) << "," << p.py(lo[c]) << " ";
    if (hi[c] != lo[c]) out << p.x0 + static_cast<double>(c) << "," << p.py(hi[c]) << " ";
  }
  out << "'/>\n";
}

}  // namespace maglev::review
