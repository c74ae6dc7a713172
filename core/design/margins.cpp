#include "core/design/margins.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace maglev::core::design {
namespace {

using Complex = std::complex<double>;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Bisection in log ω for a root of f bracketed by [lo, hi] (f(lo), f(hi) of opposite signs).
template <typename F>
double bisect_log(const F& f, double lo, double hi) {
  const bool lo_negative = f(lo) < 0.0;
  for (int k = 0; k < 100 && hi / lo > 1.0 + 1e-15; ++k) {
    const double mid = std::sqrt(lo * hi);
    if ((f(mid) < 0.0) == lo_negative) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return std::sqrt(lo * hi);
}

double phase_margin_deg(Complex l) {
  double pm = 180.0 + std::arg(l) * 180.0 / std::numbers::pi;  // arg in (−π, π]
  if (pm > 180.0) pm -= 360.0;
  return pm;
}

void check_siso(int outputs, int inputs) {
  if (outputs != 1 || inputs != 1) {
    throw std::invalid_argument("stability_margins: the loop must be SISO (1x1), got " +
                                std::to_string(outputs) + "x" + std::to_string(inputs));
  }
}

// Two decades beyond the slowest and fastest nonzero pole.
void default_grid(const Eigen::MatrixXd& A, MarginOptions& options) {
  double slow = kInf;
  double fast = 0.0;
  if (A.rows() > 0) {
    for (const Complex p : A.eigenvalues()) {
      const double magnitude = std::abs(p);
      if (magnitude > 1e-12) {
        slow = std::min(slow, magnitude);
        fast = std::max(fast, magnitude);
      }
    }
  }
  if (fast == 0.0) slow = fast = 1.0;
  if (options.omega_min_rad_s <= 0.0) options.omega_min_rad_s = 1e-2 * slow;
  if (options.omega_max_rad_s <= 0.0) options.omega_max_rad_s = 1e2 * fast;
}

}  // namespace

SensitivityZone iso14839_zone(double peak_sensitivity) {
  if (peak_sensitivity < 3.0) return SensitivityZone::A;
  if (peak_sensitivity <= 4.0) return SensitivityZone::B;
  if (peak_sensitivity <= 5.0) return SensitivityZone::C;
  return SensitivityZone::D;
}

const char* to_string(SensitivityZone zone) {
  switch (zone) {
    case SensitivityZone::A:
      return "A";
    case SensitivityZone::B:
      return "B";
    case SensitivityZone::C:
      return "C";
    case SensitivityZone::D:
      return "D";
  }
  return "?";
}

StabilityMargins stability_margins(const LoopResponse& loop, const MarginOptions& options) {
  const double w_min = options.omega_min_rad_s;
  const double w_max = options.omega_max_rad_s;
  if (!(w_min > 0.0) || !(w_max > w_min) || !std::isfinite(w_max) ||
      options.points_per_decade < 2) {
    throw std::invalid_argument(
        "stability_margins: need 0 < omega_min < omega_max (finite) and points_per_decade >= 2");
  }
  const int count =
      std::max(3,
               static_cast<int>(std::ceil(options.points_per_decade * std::log10(w_max / w_min)))) +
      1;
  std::vector<double> omega(static_cast<std::size_t>(count));
  std::vector<Complex> response(omega.size());
  for (std::size_t i = 0; i < omega.size(); ++i) {
    omega[i] = w_min * std::pow(w_max / w_min, static_cast<double>(i) / (count - 1));
    response[i] = loop(omega[i]);
  }

  StabilityMargins margins;
  margins.gain_margin_db = kInf;
  margins.phase_margin_deg = kInf;
  auto consider_phase_crossover = [&](double w, Complex l) {
    const double gm_db = -20.0 * std::log10(std::abs(l));
    if (std::abs(gm_db) < std::abs(margins.gain_margin_db)) {
      margins.gain_margin_db = gm_db;
      margins.phase_crossover_rad_s = w;
    }
  };
  const Complex dc = loop(0.0);
  if (std::isfinite(dc.real()) && std::isfinite(dc.imag()) && dc.real() < 0.0 &&
      std::abs(dc.imag()) <= 1e-12 * std::abs(dc)) {
    consider_phase_crossover(0.0, dc);
  }
  auto log_gain = [&](double w) { return std::log(std::abs(loop(w))); };
  auto imaginary = [&](double w) { return loop(w).imag(); };
  for (std::size_t i = 0; i + 1 < omega.size(); ++i) {
    const Complex l0 = response[i];
    const Complex l1 = response[i + 1];
    if ((std::abs(l0) - 1.0) * (std::abs(l1) - 1.0) <= 0.0 && std::abs(l0) != std::abs(l1)) {
      const double w = bisect_log(log_gain, omega[i], omega[i + 1]);
      const double pm = phase_margin_deg(loop(w));
      if (std::abs(pm) < std::abs(margins.phase_margin_deg)) {
        margins.phase_margin_deg = pm;
        margins.gain_crossover_rad_s = w;
      }
    }
    if (l0.imag() * l1.imag() < 0.0 || (l1.imag() == 0.0 && l0.imag() != 0.0)) {
      const double w = bisect_log(imaginary, omega[i], omega[i + 1]);
      const Complex l = loop(w);
      if (l.real() < 0.0) consider_phase_crossover(w, l);
    }
  }

  // Sensitivity peak: best grid point, then golden-section search on log ω between neighbours.
  auto sensitivity = [&](double w) { return 1.0 / std::abs(1.0 + loop(w)); };
  std::size_t best = 0;
  for (std::size_t i = 1; i < omega.size(); ++i) {
    if (1.0 / std::abs(1.0 + response[i]) > 1.0 / std::abs(1.0 + response[best])) best = i;
  }
  double lo = std::log(omega[best == 0 ? 0 : best - 1]);
  double hi = std::log(omega[std::min(best + 1, omega.size() - 1)]);
  const double golden = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int k = 0; k < 100 && hi - lo > 1e-14; ++k) {
    const double a = hi - golden * (hi - lo);
    const double b = lo + golden * (hi - lo);
    if (sensitivity(std::exp(a)) > sensitivity(std::exp(b))) {
      hi = b;
    } else {
      lo = a;
    }
  }
  const double refined = std::exp(0.5 * (lo + hi));
  const double grid_best = 1.0 / std::abs(1.0 + response[best]);
  if (sensitivity(refined) >= grid_best) {
    margins.peak_sensitivity = sensitivity(refined);
    margins.peak_sensitivity_rad_s = refined;
  } else {
    margins.peak_sensitivity = grid_best;
    margins.peak_sensitivity_rad_s = omega[best];
  }
  margins.zone = iso14839_zone(margins.peak_sensitivity);
  return margins;
}

StabilityMargins stability_margins(const StateSpace& loop, const MarginOptions& options) {
  check_siso(loop.output_count(), loop.input_count());
  MarginOptions grid = options;
  default_grid(loop.A, grid);
  const auto response = [&loop](double w) -> Complex {
    try {
      return frequency_response(loop, w)(0, 0);
    } catch (const std::domain_error&) {
      return {kInf, kInf};  // a pole on the axis (an integrator at ω = 0)
    }
  };
  return stability_margins(response, grid);
}

StabilityMargins stability_margins(const DiscreteStateSpace& loop, const MarginOptions& options) {
  check_siso(loop.output_count(), loop.input_count());
  MarginOptions grid = options;
  const double nyquist = std::numbers::pi / loop.Ts;
  if (grid.omega_max_rad_s <= 0.0) grid.omega_max_rad_s = nyquist;
  if (grid.omega_min_rad_s <= 0.0) grid.omega_min_rad_s = 1e-5 * nyquist;
  const auto response = [&loop](double w) -> Complex {
    try {
      return frequency_response(loop, w)(0, 0);
    } catch (const std::domain_error&) {
      return {kInf, kInf};
    }
  };
  return stability_margins(response, grid);
}

}  // namespace maglev::core::design
