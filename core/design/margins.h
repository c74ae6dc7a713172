#pragma once

#include <complex>
#include <functional>
#include <optional>

#include "core/design/lti.h"

namespace maglev::core::design {

/// Peak-sensitivity zones of ISO 14839-3 (rotor AMB stability margin), on |S|max as an absolute
/// number: A below 3 (9.5 dB, newly commissioned machines), B from 3 to 4 inclusive (12 dB,
/// unrestricted long-term operation), C above 4 up to 5 inclusive (14 dB, limited operation), D
/// above 5 (damage may occur). Issue 4 named A–C; issue 14 adds D, so a zone-C loop of before
/// with |S|max > 5 now reads D.
enum class SensitivityZone { A, B, C, D };
/// Zone limits on |S|max: A/B, B/C, C/D.
inline constexpr double kIso14839ZoneLimits[3] = {3.0, 4.0, 5.0};

SensitivityZone iso14839_zone(double peak_sensitivity);
const char* to_string(SensitivityZone zone);

/// Classical stability margins of a SISO loop L (negative feedback: S = 1/(1 + L)). A margin
/// that does not exist (no crossing) is +inf with no frequency. With several crossings the
/// margin of smallest magnitude is reported (the smallest gain change, up or down, or phase
/// change, lag or lead, that puts L on −1): for open-loop unstable plants such as the ball the
/// binding gain margin is often a gain *reduction*, i.e. negative dB.
struct StabilityMargins {
  double gain_margin_db = 0.0;                  ///< −20·log10|L(jω_pc)|
  std::optional<double> phase_crossover_rad_s;  ///< where L(jω) is real and negative
  double phase_margin_deg = 0.0;                ///< 180° + ∠L(jω_gc), wrapped to (−180, 180]
  std::optional<double> gain_crossover_rad_s;   ///< where |L(jω)| = 1
  double peak_sensitivity = 0.0;                ///< max_ω 1/|1 + L(jω)|
  double peak_sensitivity_rad_s = 0.0;
  SensitivityZone zone = SensitivityZone::A;  ///< iso14839_zone(peak_sensitivity)
};

/// Frequency grid of the search: log-spaced, omega_min..omega_max [rad/s]. Zero bounds mean
/// "choose": two decades beyond the slowest and fastest pole of the loop (Nyquist for discrete).
struct MarginOptions {
  double omega_min_rad_s = 0.0;
  double omega_max_rad_s = 0.0;
  int points_per_decade = 200;
};

/// L(jω) as a function of ω [rad/s], for loops not held as one state-space model (a delay, a
/// product of responses). It may return a non-finite value at ω = 0 (an integrator).
using LoopResponse = std::function<std::complex<double>(double omega_rad_s)>;

/// Margins found on the grid and refined: crossings of |L| = 1 and of Im L = 0 (with Re L < 0)
/// by bisection between bracketing grid points, the sensitivity peak by golden-section search
/// around the largest grid value. ω = 0 counts as a phase crossover when L(0) is finite, real and
/// negative (a loop whose DC gain is below −1 has a gain-reduction margin there). Features
/// narrower than the grid spacing can be missed: raise points_per_decade for very light damping.
/// omega_min and omega_max must be given (> 0) here. Throws std::invalid_argument on a bad grid.
StabilityMargins stability_margins(const LoopResponse& loop, const MarginOptions& options);

/// Margins of a SISO continuous loop L(s) = C(sI − A)⁻¹B + D; throws std::invalid_argument if
/// the system is not 1×1.
StabilityMargins stability_margins(const StateSpace& loop, const MarginOptions& options = {});

/// Margins of a SISO discrete loop, on z = e^{jωTs} for ω up to the Nyquist frequency π/Ts.
StabilityMargins stability_margins(const DiscreteStateSpace& loop,
                                   const MarginOptions& options = {});

}  // namespace maglev::core::design
