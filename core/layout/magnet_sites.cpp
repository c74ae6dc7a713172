#include "core/layout/magnet_sites.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace maglev::core::layout {

namespace fp = flexible_plate;

MagnetSites::MagnetSites(const fp::PlateParameters& plate, const LayoutConstraints& constraints)
    : pitch_m_(constraints.magnet_pitch_m) {
  const double side = 2.0 * constraints.magnet_half_width_m;
  if (!(pitch_m_ >= side - 1e-12)) {
    throw std::invalid_argument("MagnetSites: magnet_pitch_m must be >= the magnet side (" +
                                std::to_string(side) + " m), or magnets would overlap");
  }
  const auto fit = [&](double length) {
    const double room = length - side;
    return room < 0.0 ? 0 : static_cast<int>(std::floor(room / pitch_m_ + 1e-9)) + 1;
  };
  columns_ = fit(plate.length_x_m);
  rows_ = fit(plate.width_y_m);
  const double x0 = 0.5 * (plate.length_x_m - (columns_ - 1) * pitch_m_);
  const double y0 = 0.5 * (plate.width_y_m - (rows_ - 1) * pitch_m_);
  for (int b = 0; b < rows_; ++b) {
    for (int a = 0; a < columns_; ++a) positions_.push_back({x0 + a * pitch_m_, y0 + b * pitch_m_});
  }
}

int MagnetSites::site_at(const fp::PlanePoint& p) const {
  if (count() == 0) return -1;
  const int a = static_cast<int>(std::lround((p.x_m - positions_[0].x_m) / pitch_m_));
  const int b = static_cast<int>(std::lround((p.y_m - positions_[0].y_m) / pitch_m_));
  if (a < 0 || b < 0 || a >= columns_ || b >= rows_) return -1;
  const int s = a + b * columns_;
  return std::hypot(positions_[s].x_m - p.x_m, positions_[s].y_m - p.y_m) < 1e-6 ? s : -1;
}

int MagnetSites::nearest_on_offset2(int site, std::span<const std::uint8_t> on) const {
  const int a0 = site % columns_;
  const int b0 = site / columns_;
  int best = -1;
  const auto visit = [&](int a, int b) {
    if (a < 0 || b < 0 || a >= columns_ || b >= rows_ || !on[a + b * columns_]) return;
    const int d2 = (a - a0) * (a - a0) + (b - b0) * (b - b0);
    if (best < 0 || d2 < best) best = d2;
  };
  const int max_ring = std::max(columns_, rows_);
  for (int ring = 1; ring <= max_ring; ++ring) {
    for (int a = a0 - ring; a <= a0 + ring; ++a) {
      visit(a, b0 - ring);
      visit(a, b0 + ring);
    }
    for (int b = b0 - ring + 1; b <= b0 + ring - 1; ++b) {
      visit(a0 - ring, b);
      visit(a0 + ring, b);
    }
    // Every site of ring k + 1 is at least (k + 1)² away (squared offsets).
    if (best >= 0 && best < (ring + 1) * (ring + 1)) break;
  }
  return best;
}

double MagnetSites::nearest_on_distance_m(int site, std::span<const std::uint8_t> on) const {
  const int d2 = nearest_on_offset2(site, on);
  return d2 < 0 ? std::numeric_limits<double>::infinity() : pitch_m_ * std::sqrt(double(d2));
}
}  // namespace maglev::core::layout
