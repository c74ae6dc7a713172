#include "ball_pd_law.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace raw_dds {
namespace {
constexpr double kMu0_h_per_m = 4e-7 * std::numbers::pi;
}  // namespace

BallPdLaw::BallPdLaw(const BallPdParameters& p) : p_(p) {
  const double n2_mu0_s = p.coil_turns * p.coil_turns * kMu0_h_per_m * p.core_area_m2;
  x0_m_ = p.magnetic_path_m / (2.0 * p.relative_permeability);
  i_per_gap_a_per_m_ = std::sqrt(p.mass_kg * p.gravity_m_s2 / (n2_mu0_s / 4.0));
  const double inductance_h =
      n2_mu0_s / (p.magnetic_path_m / p.relative_permeability + 2.0 * p.operating_gap_m);
  kc_v_per_a_ = p.current_loop_bandwidth_rad_s * inductance_h - p.coil_resistance_ohm;
  // Tustin's v_k = a·v_{k-1} + b·(y_k − y_{k-1}) of s/(tau·s + 1).
  const double tau = p.derivative_filter_s, ts = p.sample_period_s;
  filter_a_ = (2.0 * tau - ts) / (2.0 * tau + ts);
  filter_b_ = 2.0 / (2.0 * tau + ts);
  fade_ = std::exp(-ts / p.takeover_fade_s);
}

void BallPdLaw::reset() {
  primed_ = false;
  velocity_m_s_ = 0.0;
  offset_a_ = 0.0;
  have_step_ = false;
}

void BallPdLaw::track(double applied_voltage_v, bool driven, bool active) {
  if (!driven || !have_step_) {
    offset_a_ = 0.0;
    return;
  }
  // The current command that u_k stands for: the current loop inverted at the coil current the
  // answer to the previous sample was computed with.
  const double r_kc = p_.coil_resistance_ohm + kc_v_per_a_;
  const double applied_current_a = (applied_voltage_v + kc_v_per_a_ * last_coil_current_a_) / r_kc;
  offset_a_ = applied_current_a - last_pd_current_a_;
  if (active) offset_a_ *= fade_;
}

double BallPdLaw::step(double gap_m, double reference_m, double coil_current_a) {
  if (!primed_) {
    primed_ = true;  // the first sample only primes the derivative: no kick at a cold start
    previous_gap_m_ = gap_m;
  }
  velocity_m_s_ = filter_a_ * velocity_m_s_ + filter_b_ * (gap_m - previous_gap_m_);
  previous_gap_m_ = gap_m;
  const double pd_current_a = (reference_m + x0_m_) * i_per_gap_a_per_m_ +
                              p_.kp_a_per_m * (gap_m - reference_m) +
                              p_.kd_a_s_per_m * velocity_m_s_;
  const double current_a = pd_current_a + offset_a_;
  const double voltage_v =
      (p_.coil_resistance_ohm + kc_v_per_a_) * current_a - kc_v_per_a_ * coil_current_a;
  have_step_ = true;
  last_pd_current_a_ = pd_current_a;
  last_coil_current_a_ = coil_current_a;
  return std::clamp(voltage_v, p_.voltage_min_v, p_.voltage_max_v);
}

}  // namespace raw_dds
