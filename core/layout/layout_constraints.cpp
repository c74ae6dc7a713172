#include "core/layout/layout_constraints.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/layout/unit_supports.h"

namespace maglev::core::layout {

namespace fp = flexible_plate;

namespace {

// Footprints may touch: a separation short of the limit by less than this is not an overlap (the
// positions come from a 10 mm grid and a 40 mm lattice, so rounding must not decide).
constexpr double kTouch_m = 1e-9;

std::string mm(double metres) {
  std::ostringstream out;
  out << metres * 1e3 << " mm";
  return out.str();
}

}  // namespace

void LayoutConstraints::validate(const fp::PlateParameters& plate) const {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("layout constraints: ") + name +
                                  " must be finite and > 0");
    }
  };
  positive(unit_half_width_m, "unit_half_width_m");
  positive(magnet_half_width_m, "magnet_half_width_m");
  positive(magnet_pitch_m, "magnet_pitch_m");
  positive(min_spread_m, "min_spread_m");
  if (!(edge_margin_m >= 0.0) || !std::isfinite(edge_margin_m)) {
    throw std::invalid_argument("layout constraints: edge_margin_m must be finite and >= 0");
  }
  if (!(min_unit_force_n >= 0.0) || !std::isfinite(min_unit_force_n)) {
    throw std::invalid_argument("layout constraints: min_unit_force_n must be finite and >= 0");
  }
  if (unit_count < 3) {
    throw std::invalid_argument("layout constraints: " + std::to_string(unit_count) +
                                " units cannot hold a free plate (>= 3 non-collinear needed)");
  }
  // Where unit centres may go, and how many non-overlapping units fit (squares of side 2h need
  // centres 2h apart in x or y: a lattice of pitch 2h is the densest arrangement).
  const double reach = unit_half_width_m + edge_margin_m;
  const double room_x = plate.length_x_m - 2.0 * reach;
  const double room_y = plate.width_y_m - 2.0 * reach;
  if (room_x < 0.0 || room_y < 0.0) {
    throw std::invalid_argument("layout constraints are impossible: a unit footprint of " +
                                mm(2 * unit_half_width_m) + " with " + mm(edge_margin_m) +
                                " edge margins does not fit on the " + mm(plate.length_x_m) +
                                " x " + mm(plate.width_y_m) + " plate");
  }
  const double pitch = 2.0 * unit_half_width_m;
  const int fit_x = static_cast<int>(std::floor(room_x / pitch + 1e-9)) + 1;
  const int fit_y = static_cast<int>(std::floor(room_y / pitch + 1e-9)) + 1;
  if (fit_x * fit_y < unit_count) {
    throw std::invalid_argument("layout constraints are impossible: at most " +
                                std::to_string(fit_x * fit_y) + " non-overlapping units of " +
                                mm(2 * unit_half_width_m) + " fit between the margins, " +
                                std::to_string(unit_count) + " are needed");
  }
  // The widest spread any layout can reach: units at the corners of the allowed region first.
  std::vector<fp::PlanePoint> spread_out;
  const double x0 = reach, x1 = plate.length_x_m - reach;
  const double y0 = reach, y1 = plate.width_y_m - reach;
  for (const fp::PlanePoint p : {fp::PlanePoint{x0, y0}, fp::PlanePoint{x1, y1},
                                 fp::PlanePoint{x1, y0}, fp::PlanePoint{x0, y1}}) {
    if (static_cast<int>(spread_out.size()) < unit_count) spread_out.push_back(p);
  }
  for (int k = static_cast<int>(spread_out.size()); k < unit_count; ++k) {
    spread_out.push_back({0.5 * (x0 + x1), 0.5 * (y0 + y1)});
  }
  const double best_spread = spread_from_line_m(spread_out);
  if (best_spread < min_spread_m) {
    throw std::invalid_argument(
        "layout constraints are impossible: units can be at most " + mm(best_spread) +
        " (RMS) from a line between the margins, min_spread_m asks for " + mm(min_spread_m));
  }
  if (2.0 * magnet_half_width_m > std::min(plate.length_x_m, plate.width_y_m)) {
    throw std::invalid_argument("layout constraints are impossible: a magnet of " +
                                mm(2 * magnet_half_width_m) + " does not fit on the plate");
  }
  const double weight_n = plate.weight_n();
  if (min_unit_force_n * unit_count > weight_n) {
    std::ostringstream out;
    out << "layout constraints are impossible: " << unit_count << " units carrying at least "
        << min_unit_force_n << " N each need " << min_unit_force_n * unit_count
        << " N, the plate weighs " << weight_n << " N (and magnets only take load off the units)";
    throw std::invalid_argument(out.str());
  }
}

std::string LayoutConstraints::unit_violation(const fp::PlateParameters& plate,
                                              std::span<const fp::PlanePoint> units_m) const {
  if (static_cast<int>(units_m.size()) != unit_count) {
    return std::to_string(units_m.size()) + " units, the layout needs " +
           std::to_string(unit_count);
  }
  const double reach = unit_half_width_m + edge_margin_m;
  for (std::size_t a = 0; a < units_m.size(); ++a) {
    const fp::PlanePoint& p = units_m[a];
    if (!(p.x_m >= reach - kTouch_m && p.x_m <= plate.length_x_m - reach + kTouch_m &&
          p.y_m >= reach - kTouch_m && p.y_m <= plate.width_y_m - reach + kTouch_m)) {
      return "unit " + std::to_string(a) + " at (" + mm(p.x_m) + ", " + mm(p.y_m) +
             ") is not inside the plate with its footprint and margins (centre within " +
             mm(reach) + " of an edge)";
    }
    for (std::size_t b = 0; b < a; ++b) {
      const double apart =
          std::max(std::abs(p.x_m - units_m[b].x_m), std::abs(p.y_m - units_m[b].y_m));
      if (apart < 2.0 * unit_half_width_m - kTouch_m) {
        return "units " + std::to_string(b) + " and " + std::to_string(a) + " overlap (" +
               mm(apart) + " apart, footprints need " + mm(2 * unit_half_width_m) + ")";
      }
    }
  }
  const double spread = spread_from_line_m(units_m);
  if (spread < min_spread_m) {
    return "the units are collinear or nearly so (" + mm(spread) +
           " RMS from their best-fit line, at least " + mm(min_spread_m) +
           " needed: the free plate would turn about that line)";
  }
  return "";
}

bool LayoutConstraints::magnet_blocked_by_unit(const fp::PlanePoint& magnet_m,
                                               const fp::PlanePoint& unit_m) const {
  const double apart =
      std::max(std::abs(magnet_m.x_m - unit_m.x_m), std::abs(magnet_m.y_m - unit_m.y_m));
  return apart < unit_half_width_m + magnet_half_width_m - kTouch_m;
}

}  // namespace maglev::core::layout
