#pragma once

#include "core/design/lti.h"

namespace maglev::core::design {

/// Zero-order-hold discretisation: the input is held constant over each sample, so the discrete
/// state equals the continuous state at the sampling instants exactly. Ad = e^{A·Ts} and
/// Bd = ∫₀^Ts e^{A·τ}dτ·B are read from one exponential of the block matrix [[A, B], [0, 0]]·Ts
/// (Van Loan's trick), which stays valid when A is singular (integrators), unlike
/// A⁻¹(e^{A·Ts} − I)·B. Cd = C, Dd = D. Throws std::invalid_argument unless Ts is finite, > 0.
DiscreteStateSpace c2d_zoh(const StateSpace& sys, double Ts);

/// Tustin (bilinear) discretisation s ← (2/T)·(z − 1)/(z + 1), with T = Ts, or, when
/// prewarp_rad_s = ω0 > 0, T = 2·tan(ω0·Ts/2)/ω0 so that the discrete frequency response at ω0
/// equals the continuous one exactly. Realisation (with M = (I − A·T/2)⁻¹):
/// Ad = M·(I + A·T/2), Bd = T·M·B, Cd = C·M, Dd = D + (T/2)·C·M·B; its state is not the
/// continuous state at the sampling instants (Tustin preserves the transfer function, not the
/// state). Throws std::invalid_argument for Ts ≤ 0, ω0 < 0 or ω0 ≥ π/Ts (beyond Nyquist), and
/// std::domain_error if 2/T is an eigenvalue of A (the map is singular there).
DiscreteStateSpace c2d_tustin(const StateSpace& sys, double Ts, double prewarp_rad_s = 0.0);

}  // namespace maglev::core::design
