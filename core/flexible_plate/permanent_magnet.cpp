#include "core/flexible_plate/permanent_magnet.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace maglev::core::flexible_plate {

void PermanentMagnetLaw::validate() const {
  const auto check = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("PermanentMagnetLaw.") + name +
                                  " must be finite and > 0");
    }
  };
  check(contact_force_n, "contact_force_n");
  check(decay_length_m, "decay_length_m");
  check(exponent, "exponent");
  check(interaction_length_m, "interaction_length_m");
  if (!(interaction_gain >= 0.0) || !std::isfinite(interaction_gain)) {
    throw std::invalid_argument("PermanentMagnetLaw.interaction_gain must be finite and >= 0");
  }
}

double PermanentMagnetLaw::force_n(double gap_m) const {
  return contact_force_n / std::pow(1.0 + std::max(gap_m, 0.0) / decay_length_m, exponent);
}

double PermanentMagnetLaw::interaction_factor(double nearest_distance_m) const {
  if (!std::isfinite(nearest_distance_m)) return 1.0;
  return 1.0 + interaction_gain * std::exp(-nearest_distance_m / interaction_length_m);
}

Eigen::VectorXd permanent_magnet_load_n(const PlateGrid& grid, const PermanentMagnetLaw& law,
                                        std::span<const PlanePoint> positions_m, double gap_m) {
  law.validate();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(grid.node_count());
  const double base_n = law.force_n(gap_m);
  for (std::size_t a = 0; a < positions_m.size(); ++a) {
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b < positions_m.size(); ++b) {
      if (a == b) continue;
      nearest = std::min(nearest, std::hypot(positions_m[a].x_m - positions_m[b].x_m,
                                             positions_m[a].y_m - positions_m[b].y_m));
    }
    grid.add_point_force(positions_m[a], -base_n * law.interaction_factor(nearest), f);
  }
  return f;
}

}  // namespace maglev::core::flexible_plate
