#pragma once

#include <array>
#include <complex>
#include <span>
#include <string_view>

#include "core/controller.h"
#include "core/current_loop.h"
#include "core/derivative_filter.h"
#include "core/linear_model.h"

namespace maglev::core {

/// PD gains on the current command [A/m, A·s/m].
struct PdGains {
  double proportional_a_per_m = 0.0;
  double derivative_a_s_per_m = 0.0;
};

/// Places the two poles of a 2-state current-input model [x, ẋ] under i − I = Kp·x + Kd·ẋ
/// (closed loop A + B·[Kp Kd]). Throws std::invalid_argument for other model shapes.
PdGains design_pd(const LinearModel& current_input_model,
                  const std::array<std::complex<double>, 2>& poles);

/// Configuration of PdController; SI units throughout.
struct PdControllerConfig {
  double sample_period_s = 1e-4;
  PdGains gains{};
  /// Feedforward I_eq(r) = (r + x0)·c of a single-magnet force law f = k·(i/(x + x0))²:
  /// c = sqrt(m·g/k) [A/m] and x0 [m].
  double equilibrium_current_per_gap_a_per_m = 576.8;
  double gap_offset_m = 1.0 / 60000.0;
  double coil_resistance_ohm = 10.0;                 ///< R̂ of the current loop
  double current_loop_gain_v_per_a = 33.7;           ///< Kc of the current loop
  double derivative_time_constant_s = 1.0 / 3000.0;  ///< τ of the velocity filter, ≥ Ts
  VoltageLimits voltage_limits{};

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// PD law of paper 000 eq. (20) on the current command, with operating-current feedforward:
/// i_ref = I_eq(r_k) + Kp·(y_k − r_k) + Kd·v_k, v_k a Tustin dirty derivative of y (derivative on
/// the measurement, so reference steps give no kick), then the inner CurrentLoop and the clamp.
/// Kp, Kd > 0 push current up when the ball falls away. The feedforward makes the static error
/// zero on the nominal model at any reference; eq. (21) of the paper, without it, reaches zero
/// error only if its gains are read per millimetre (a loop gain ≫ Km). The law is static apart
/// from the derivative filter, which step() keeps following y: there is no state that the applied
/// voltage could correct, so track() does nothing (switching a PD in is only as smooth as the two
/// laws agree; switching from it to an integrating law is bumpless through that law's track()).
class PdController final : public Controller {
 public:
  explicit PdController(const PdControllerConfig& config);

  std::string_view kind() const override { return "pd"; }
  int channel_count() const override { return 1; }
  double sample_period_s() const override { return config_.sample_period_s; }
  const VoltageLimits& voltage_limits() const override { return config_.voltage_limits; }
  void reset() override;
  void step(const PlantSignals& s, std::span<double> voltage_v) override;
  void track(const PlantSignals& s) override;

  const PdControllerConfig& config() const { return config_; }

 private:
  PdControllerConfig config_;
  CurrentLoop current_loop_;
  DerivativeFilter velocity_filter_;
};

}  // namespace maglev::core
