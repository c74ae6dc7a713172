#include "lead_lag.h"

#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/design/c2d.h"

namespace my_controller {

namespace core = maglev::core;
namespace design = maglev::core::design;

BallOperatingPoint ball_operating_point(const core::LinearModel& m) {
  const bool shaped = m.A.rows() == 3 && m.A.cols() == 3 && m.B.rows() == 3 && m.B.cols() == 1 &&
                      m.C.rows() >= 1 && m.C.cols() == 3 && m.x_op.size() == 3;
  if (!shaped) {
    throw std::invalid_argument(
        "lead_lag: needs the ball's model (3 states [x, dx/dt, i], one "
        "input), got " +
        std::to_string(m.A.rows()) + " states and " + std::to_string(m.B.cols()) + " inputs");
  }
  // The input must drive the current alone, the current must pull the ball up (A(1,2) < 0) and
  // the first output must be the gap: otherwise the numbers below mean something else.
  if (m.B(0, 0) != 0.0 || m.B(1, 0) != 0.0 || !(m.B(2, 0) > 0.0) || !(m.A(1, 2) < 0.0) ||
      !(m.A(1, 0) > 0.0) || m.A(2, 0) != 0.0 || m.A(2, 1) != 0.0 || !(m.A(2, 2) < 0.0) ||
      m.C(0, 0) != 1.0 || m.C(0, 1) != 0.0 || m.C(0, 2) != 0.0) {
    throw std::invalid_argument(
        "lead_lag: the rig's model is not a coil lifting a ball (state [x, dx/dt, i], the "
        "current first order in the command, output x)");
  }
  BallOperatingPoint p;
  p.gap_m = m.x_op[0];
  p.current_a = m.x_op[2];
  p.current_per_gap_a_per_m = -m.A(1, 0) / m.A(1, 2);
  p.inductance_h = 1.0 / m.B(2, 0);
  p.coil_resistance_ohm = -m.A(2, 2) * p.inductance_h;
  return p;
}

Section Section::tustin(double gain, double zero_rad_s, double pole_rad_s, double ts) {
  const double w = 2.0 / ts;
  Section s;
  s.b0 = gain * (w + zero_rad_s) / (w + pole_rad_s);
  s.b1 = gain * (zero_rad_s - w) / (w + pole_rad_s);
  s.a1 = (pole_rad_s - w) / (w + pole_rad_s);
  return s;
}

LeadLagController::LeadLagController(const LeadLagGains& gains, const BallOperatingPoint& plant,
                                     double ts, const core::VoltageLimits& limits)
    : ts_(ts),
      limits_(limits),
      plant_(plant),
      gain_a_per_m_(gains.gain_a_per_m),
      loop_gain_v_per_a_(gains.current_loop_bandwidth_rad_s * plant.inductance_h -
                         plant.coil_resistance_ohm) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("lead_lag: " + what); };
  if (!(ts > 0.0) || !std::isfinite(ts)) fail("the sample period must be > 0");
  if (!(gains.gain_a_per_m > 0.0) || !std::isfinite(gains.gain_a_per_m)) {
    fail("gain_a_per_m must be > 0");
  }
  if (!(gains.lead_zero_rad_s > 0.0 && gains.lead_zero_rad_s < gains.lead_pole_rad_s)) {
    fail("a lead needs 0 < lead_zero_rad_s < lead_pole_rad_s");
  }
  // Tustin folds frequencies onto [0, π/Ts); a corner beyond it is not what the file says.
  if (!(gains.lead_pole_rad_s < std::numbers::pi / ts)) fail("lead_pole_rad_s must be below pi/Ts");
  if (!(gains.lag_pole_rad_s > 0.0 && gains.lag_pole_rad_s <= gains.lag_zero_rad_s &&
        gains.lag_zero_rad_s < std::numbers::pi / ts)) {
    fail("a lag needs 0 < lag_pole_rad_s <= lag_zero_rad_s < pi/Ts");
  }
  if (!(loop_gain_v_per_a_ >= 0.0) || !std::isfinite(loop_gain_v_per_a_)) {
    fail("current_loop_bandwidth_rad_s must be at least the coil's own R/L (" +
         std::to_string(plant.coil_resistance_ohm / plant.inductance_h) + " rad/s)");
  }
  if (!(limits.min_v < limits.max_v)) fail("voltage limits: min must be < max");
  lead_ = Section::tustin(gains.lead_pole_rad_s / gains.lead_zero_rad_s, gains.lead_zero_rad_s,
                          gains.lead_pole_rad_s, ts);
  lag_ = Section::tustin(1.0, gains.lag_zero_rad_s, gains.lag_pole_rad_s, ts);
}

void LeadLagController::reset() {
  lead_.state = 0.0;
  lag_.state = 0.0;
  has_last_step_ = false;
}

double LeadLagController::current_command_a(double voltage_v, double coil_current_a) const {
  return (voltage_v + loop_gain_v_per_a_ * coil_current_a) /
         (plant_.coil_resistance_ohm + loop_gain_v_per_a_);
}

void LeadLagController::step(const core::PlantSignals& s, std::span<double> voltage_v) {
  const double gap_m = s.gap_m[0] - plant_.gap_m;
  const double reference_m = s.reference_m[0] - plant_.gap_m;
  const double coil_current_a = s.coil_current_a[0];

  const double lead = lead_.output(gap_m);
  const double error_m = lead - reference_.lag_weight * reference_m;
  const double lag = lag_.output(error_m);
  const double feedforward_a =
      plant_.current_a +
      (plant_.current_per_gap_a_per_m + reference_.extra_feedforward_a_per_m) * reference_m;
  const double command_a = feedforward_a + gain_a_per_m_ * lag;
  const double unclamped_v = (plant_.coil_resistance_ohm + loop_gain_v_per_a_) * command_a -
                             loop_gain_v_per_a_ * coil_current_a;
  const double output_v = limits_.clamp(unclamped_v);

  lead_.advance(gap_m, lead);
  lag_.advance(error_m, lag);
  has_last_step_ = true;
  last_seq_ = s.seq;
  last_feedforward_a_ = feedforward_a;
  last_lag_output_ = lag;
  last_coil_current_a_ = coil_current_a;
  last_unclamped_v_ = unclamped_v;
  last_output_v_ = output_v;
  if (!voltage_v.empty()) voltage_v[0] = output_v;
}

void LeadLagController::track(const core::PlantSignals& s) {
  const double applied_v = s.applied_voltage_v[0];
  if (!std::isfinite(applied_v) || !std::isfinite(s.gap_m[0]) ||
      !std::isfinite(s.coil_current_a[0]) || !std::isfinite(s.reference_m[0])) {
    return;  // nothing trustworthy to align with; keep the own state
  }
  if (has_last_step_ && s.seq == last_seq_ + 1) {
    if (applied_v == last_output_v_ && last_output_v_ == last_unclamped_v_) return;
    // The lag output that would have produced applied_v at the previous sample; its state is
    // where the difference goes (output = b0·u + state), carried into the state step() left.
    const double wanted_lag =
        (current_command_a(applied_v, last_coil_current_a_) - last_feedforward_a_) / gain_a_per_m_;
    lag_.state += -lag_.a1 * (wanted_lag - last_lag_output_);
    return;
  }
  // No step() answered the previous sample: both sections at rest for this sample, then the lag
  // moved so that this sample's output is the applied voltage.
  const double gap_m = s.gap_m[0] - plant_.gap_m;
  const double reference_m = s.reference_m[0] - plant_.gap_m;
  lead_.rest_at(gap_m);
  const double error_m = lead_.output(gap_m) - reference_.lag_weight * reference_m;
  lag_.rest_at(error_m);
  const double feedforward_a =
      plant_.current_a +
      (plant_.current_per_gap_a_per_m + reference_.extra_feedforward_a_per_m) * reference_m;
  const double wanted_lag =
      (current_command_a(applied_v, s.coil_current_a[0]) - feedforward_a) / gain_a_per_m_;
  lag_.state += wanted_lag - lag_.output(error_m);
}

design::DiscreteStateSpace LeadLagController::law() const {
  // Each section: s' = −a1·s + (b1 − a1·b0)·u, y = s + b0·u. The lag's input is the lead's
  // output; the voltage is (R + Kc)·K·lag − Kc·Δi.
  const double lead_b = lead_.b1 - lead_.a1 * lead_.b0;
  const double lag_b = lag_.b1 - lag_.a1 * lag_.b0;
  const double volts_per_lag = (plant_.coil_resistance_ohm + loop_gain_v_per_a_) * gain_a_per_m_;
  Eigen::MatrixXd ad(2, 2), bd(2, 2), cd(1, 2), dd(1, 2);
  ad << -lead_.a1, 0.0, lag_b, -lag_.a1;
  bd << lead_b, 0.0, lag_b * lead_.b0, 0.0;
  cd << volts_per_lag * lag_.b0, volts_per_lag;
  dd << volts_per_lag * lag_.b0 * lead_.b0, -loop_gain_v_per_a_;
  return design::DiscreteStateSpace(ad, bd, cd, dd, ts_);
}

design::SampledLoopPoles closed_loop_poles(const LeadLagController& law,
                                           const core::LinearModel& voltage_model) {
  // The law reads the coil current as well as the gap: the sampled plant has both as outputs.
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(2, 3);
  c(0, 0) = 1.0;
  c(1, 2) = 1.0;
  const design::StateSpace plant(voltage_model.A, voltage_model.B, c, Eigen::MatrixXd::Zero(2, 1));
  return design::sampled_loop_poles(design::c2d_zoh(plant, law.sample_period_s()), law.law());
}

void check_closed_loop(const LeadLagController& law, const core::LinearModel& voltage_model) {
  const design::SampledLoopPoles poles = closed_loop_poles(law, voltage_model);
  if (poles.spectral_radius < 1.0) return;
  std::ostringstream what;
  what << "lead_lag: the closed loop on the rig's model is unstable (largest |z| = "
       << poles.spectral_radius << " at Ts = " << law.sample_period_s()
       << " s, with the one-tick delay); poles outside the unit circle, as s = ln(z)/Ts [rad/s]:";
  for (Eigen::Index k = 0; k < poles.z.size(); ++k) {
    if (std::abs(poles.z[k]) < 1.0) continue;
    what << " " << poles.s[k].real() << (poles.s[k].imag() < 0 ? "" : "+") << poles.s[k].imag()
         << "j";
  }
  what << ". Change gain_a_per_m or the lead's zero and pole.";
  throw std::runtime_error(what.str());
}

ReferencePath cancel_slow_pole(const LeadLagGains& gains, const BallOperatingPoint& plant,
                               double slow_pole_rad_s) {
  // F(s) = f0 + f1/(s + p_lag) with f0 = c + δ − K·γ, f1 = −K·γ·(z_lag − p_lag): two equations,
  // F(0) and F(s1), for the two unknowns.
  const double k = gains.gain_a_per_m;
  const double zero = gains.lag_zero_rad_s, pole = gains.lag_pole_rad_s;
  const double c = plant.current_per_gap_a_per_m;
  if (!(zero > pole) || !(slow_pole_rad_s < 0.0) ||
      std::abs(slow_pole_rad_s + pole) < 1e-9 * pole) {
    throw std::invalid_argument("lead_lag: no reference path cancels a pole at " +
                                std::to_string(slow_pole_rad_s) + " rad/s");
  }
  const double f_dc = c - k * zero / pole;
  const double f1 = f_dc / (1.0 / pole - 1.0 / (slow_pole_rad_s + pole));
  const double f0 = -f1 / (slow_pole_rad_s + pole);
  ReferencePath path;
  path.lag_weight = -f1 / (k * (zero - pole));
  path.extra_feedforward_a_per_m = f0 - c + k * path.lag_weight;
  return path;
}

std::unique_ptr<LeadLagController> design_lead_lag(const LeadLagGains& gains,
                                                   const core::LinearModel& voltage_model,
                                                   double ts, const core::VoltageLimits& limits) {
  const BallOperatingPoint plant = ball_operating_point(voltage_model);
  auto law = std::make_unique<LeadLagController>(gains, plant, ts, limits);
  check_closed_loop(*law, voltage_model);
  if (!(gains.lag_zero_rad_s > gains.lag_pole_rad_s)) return law;  // no lag: nothing slow
  // The lag's closed-loop pole: the slowest one, real, below the lag's zero-pole pair's reach.
  const design::SampledLoopPoles poles = closed_loop_poles(*law, voltage_model);
  Eigen::Index slowest = 0;
  for (Eigen::Index k = 1; k < poles.s.size(); ++k) {
    if (std::abs(poles.s[k]) < std::abs(poles.s[slowest])) slowest = k;
  }
  const std::complex<double> s1 = poles.s[slowest];
  if (std::abs(s1.imag()) > 1e-6 * std::abs(s1)) return law;  // complex: keep γ = 1, δ = 0
  law->set_reference_path(cancel_slow_pole(gains, plant, s1.real()));
  return law;
}

}  // namespace my_controller
