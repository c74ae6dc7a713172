#include "core/ball/pd_controller.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/design/place.h"

namespace maglev::core {

PdGains design_pd(const LinearModel& current_input_model,
                  const std::array<std::complex<double>, 2>& poles) {
  if (current_input_model.A.rows() != 2 || current_input_model.A.cols() != 2 ||
      current_input_model.B.rows() != 2 || current_input_model.B.cols() != 1) {
    throw std::invalid_argument("design_pd: need a 2-state single-input model [x, dx/dt]");
  }
  // place gives eig(A − B·K); the PD adds its terms, so the gains are −K.
  const Eigen::MatrixXd k =
      -design::place(current_input_model.A, current_input_model.B,
                     std::vector<std::complex<double>>(poles.begin(), poles.end()))
           .K;
  return PdGains{k(0, 0), k(0, 1)};
}

void PdControllerConfig::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("PdControllerConfig." + what);
  };
  if (!(sample_period_s > 0.0)) fail("sample_period_s must be > 0");
  if (!std::isfinite(gains.proportional_a_per_m) || !std::isfinite(gains.derivative_a_s_per_m)) {
    fail("gains must be finite");
  }
  if (!(equilibrium_current_per_gap_a_per_m >= 0.0) || !(gap_offset_m >= 0.0)) {
    fail("equilibrium_current_per_gap_a_per_m and gap_offset_m must be >= 0");
  }
  if (!(coil_resistance_ohm >= 0.0) || !(current_loop_gain_v_per_a >= 0.0)) {
    fail("coil_resistance_ohm and current_loop_gain_v_per_a must be >= 0");
  }
  if (!(derivative_time_constant_s >= sample_period_s)) {
    fail("derivative_time_constant_s must be >= sample_period_s");
  }
  if (!(voltage_limits.min_v < voltage_limits.max_v)) {
    fail("voltage_limits: min_v must be < max_v");
  }
}

PdController::PdController(const PdControllerConfig& config)
    : config_((config.validate(), config)),
      current_loop_(config.coil_resistance_ohm, config.current_loop_gain_v_per_a),
      velocity_filter_(config.derivative_time_constant_s, config.sample_period_s) {}

void PdController::reset() { velocity_filter_.reset(); }

void PdController::step(const PlantSignals& s, std::span<double> voltage_v) {
  const double gap_m = s.gap_m[0];
  const double reference_m = s.reference_m[0];
  const double velocity_m_s = velocity_filter_.update(gap_m);
  const double feedforward_a =
      (reference_m + config_.gap_offset_m) * config_.equilibrium_current_per_gap_a_per_m;
  const double current_command_a = feedforward_a +
                                   config_.gains.proportional_a_per_m * (gap_m - reference_m) +
                                   config_.gains.derivative_a_s_per_m * velocity_m_s;
  const double output_v =
      config_.voltage_limits.clamp(current_loop_.voltage_v(current_command_a, s.coil_current_a[0]));
  if (!voltage_v.empty()) voltage_v[0] = output_v;
}

void PdController::track(const PlantSignals& /*s*/) {}

}  // namespace maglev::core
