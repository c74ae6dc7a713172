#include "core/layout/deflection_cost.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace maglev::core::layout {

void Weighting::validate() const {
  const auto check = [](double w, const char* name) {
    if (!std::isfinite(w) || w < 0.0) {
      throw std::invalid_argument(std::string("weighting: ") + name +
                                  " must be finite and >= 0, got " + std::to_string(w));
    }
  };
  check(mean_weight, "W_Z (mean deflection)");
  check(max_weight, "W_D (maximum deflection)");
  if (mean_weight == 0.0 && max_weight == 0.0) {
    throw std::invalid_argument(
        "weighting: W_Z = W_D = 0 weighs nothing: every layout would cost J = 0");
  }
  if (std::abs(mean_weight + max_weight - 1.0) > 1e-9) {
    throw std::invalid_argument("weighting: W_Z + W_D must be 1 (paper 003 eq. 4), got " +
                                std::to_string(mean_weight) + " + " + std::to_string(max_weight));
  }
}

}  // namespace maglev::core::layout
