// The drawing parts every SVG plot of the review tool shares: a panel's pixel mapping, its axes,
// and traces decimated to min/max per pixel column.
#pragma once

#include <cstddef>
#include <functional>
#include <ostream>
#include <string>

namespace maglev::review {

/// A plot area: its pixel rectangle and the time [s] and value ranges it shows.
struct SvgPanel {
  double x0 = 0, y0 = 0, w = 1, h = 1;  // pixels
  double t_min = 0, t_max = 1, v_min = 0, v_max = 1;
  double px(double t) const { return x0 + (t - t_min) / (t_max - t_min) * w; }
  double py(double v) const { return y0 + h - (v - v_min) / (v_max - v_min) * h; }
};

/// Widens [lo, hi] by 8 % each way (an empty or inverted range first to ±1 around it), so no
/// trace runs along the frame.
void pad_range(double& lo, double& hi);

/// The panel's frame, five grid lines with their values, and `label` along the left edge.
void svg_axes(std::ostream& out, const SvgPanel& panel, const std::string& label);

/// One trace: `point(i, t, v)` gives point i (false: leave it out, e.g. outside a window) for
/// i < n. Decimated to the minimum and maximum of each pixel column, so every spike stays
/// visible however long the run. `attributes` are added to the polyline element.
void svg_trace(std::ostream& out, const SvgPanel& panel, std::size_t n,
               const std::function<bool(std::size_t i, double& t, double& v)>& point,
               const std::string& colour, const std::string& attributes = "");

}  // namespace maglev::review
