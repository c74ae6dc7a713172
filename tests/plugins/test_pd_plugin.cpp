// A controller plugin for the tests, built the way an out-of-tree plugin is: only
// config/controller_plugin.h and core's headers, no library of the host. The law is the ball's
// PD on a current command with the operating current as feedforward and a software current
// loop, its coil read from the rig's linearisation. `fault:` makes it misbehave after
// `fault_after_steps` steps in the ways the host must catch: throw, NaN, overrun, allocate.
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/controller_plugin.h"

namespace {

using maglev::core::PlantSignals;

enum class Fault { kNone, kThrow, kNan, kOverrun, kAllocate };

struct PdDesign final : maglev::plugin::Design {
  double kp_a_per_m = 0.0;
  double kd_a_s_per_m = 0.0;
  double derivative_filter_s = 0.0;
  double current_loop_bandwidth_rad_s = 0.0;
  Fault fault = Fault::kNone;
  long fault_after_steps = 0;
  /// The fault starts only once the reference exceeds this (a test steps into it) [m].
  double fault_above_reference_m = -1.0;
  double overrun_s = 0.0;
};

class TestPd final : public maglev::core::Controller {
 public:
  TestPd(const PdDesign& design, double ts_s, maglev::core::VoltageLimits limits,
         double resistance_ohm, double inductance_h, double operating_gap_m,
         double operating_current_a, double current_per_gap_a_per_m)
      : design_(design),
        ts_s_(ts_s),
        limits_(limits),
        resistance_ohm_(resistance_ohm),
        current_gain_v_per_a_(design.current_loop_bandwidth_rad_s * inductance_h - resistance_ohm),
        operating_gap_m_(operating_gap_m),
        operating_current_a_(operating_current_a),
        current_per_gap_a_per_m_(current_per_gap_a_per_m) {}

  std::string_view kind() const override { return "test_pd"; }
  int channel_count() const override { return 1; }
  double sample_period_s() const override { return ts_s_; }
  const maglev::core::VoltageLimits& voltage_limits() const override { return limits_; }
  void reset() override { started_ = false; }
  void track(const PlantSignals&) override {}

  void step(const PlantSignals& s, std::span<double> voltage_v) override {
    ++steps_;
    faulting_ = faulting_ || (design_.fault != Fault::kNone && steps_ > design_.fault_after_steps &&
                              s.reference_m[0] > design_.fault_above_reference_m);
    const bool faulting = faulting_;
    if (faulting && design_.fault == Fault::kThrow) {
      throw std::runtime_error("test_pd: deliberate fault at step " + std::to_string(steps_));
    }
    if (faulting && design_.fault == Fault::kAllocate) scratch_.push_back(s.gap_m[0]);
    if (faulting && design_.fault == Fault::kOverrun) {
      const auto until =
          std::chrono::steady_clock::now() + std::chrono::duration<double>(design_.overrun_s);
      while (std::chrono::steady_clock::now() < until) {
      }
    }
    const double gap_m = s.gap_m[0];
    if (!started_) {
      previous_gap_m_ = gap_m;
      velocity_m_s_ = 0.0;
      started_ = true;
    }
    // Tustin dirty derivative of the measurement (no kick on reference steps).
    const double tau = design_.derivative_filter_s;
    velocity_m_s_ = (2.0 * (gap_m - previous_gap_m_) + (2.0 * tau - ts_s_) * velocity_m_s_) /
                    (2.0 * tau + ts_s_);
    previous_gap_m_ = gap_m;
    // Feedforward: the equilibrium current at the reference, linear in the gap for the ball's
    // force law f = k·(i/(x + x0))².
    const double feedforward_a =
        operating_current_a_ + current_per_gap_a_per_m_ * (s.reference_m[0] - operating_gap_m_);
    const double current_a = feedforward_a + design_.kp_a_per_m * (gap_m - s.reference_m[0]) +
                             design_.kd_a_s_per_m * velocity_m_s_;
    double v =
        resistance_ohm_ * current_a + current_gain_v_per_a_ * (current_a - s.coil_current_a[0]);
    if (faulting && design_.fault == Fault::kNan) v = std::nan("");
    voltage_v[0] = std::isnan(v) ? v : limits_.clamp(v);
  }

 private:
  PdDesign design_;
  double ts_s_;
  maglev::core::VoltageLimits limits_;
  double resistance_ohm_;
  double current_gain_v_per_a_;
  double operating_gap_m_;
  double operating_current_a_;
  double current_per_gap_a_per_m_;
  bool started_ = false;
  double previous_gap_m_ = 0.0;
  double velocity_m_s_ = 0.0;
  long steps_ = 0;
  bool faulting_ = false;
  std::vector<double> scratch_;
};

class TestPdPlugin final : public maglev::plugin::ControllerPlugin {
 public:
  std::string_view type_name() const override { return "test_pd"; }
  std::string_view summary() const override { return "the tests' PD plugin (ball)"; }

  std::unique_ptr<maglev::plugin::Design> parse_design(
      maglev::plugin::DesignReader& design) const override {
    auto d = std::make_unique<PdDesign>();
    d->kp_a_per_m = design.positive_number("kp_a_per_m");
    d->kd_a_s_per_m = design.positive_number("kd_a_s_per_m");
    d->derivative_filter_s = design.positive_number("derivative_filter_s");
    d->current_loop_bandwidth_rad_s = design.positive_number("current_loop_bandwidth_rad_s");
    if (design.has("fault")) {
      maglev::plugin::DesignReader& fault = design.map("fault");
      const std::string kind = fault.text("kind");
      if (kind == "throw") {
        d->fault = Fault::kThrow;
      } else if (kind == "nan") {
        d->fault = Fault::kNan;
      } else if (kind == "overrun") {
        d->fault = Fault::kOverrun;
        d->overrun_s = fault.positive_number("overrun_s");
      } else if (kind == "allocate") {
        d->fault = Fault::kAllocate;
      } else {
        fault.fail("kind", "one of throw, nan, overrun, allocate; got '" + kind + "'");
      }
      d->fault_after_steps = static_cast<long>(fault.integer("after_steps", 0, 1'000'000'000));
      d->fault_above_reference_m =
          fault.optional_number("above_reference_m").value_or(d->fault_above_reference_m);
    }
    return d;
  }

  std::unique_ptr<maglev::core::Controller> build(
      const maglev::plugin::Design& design,
      const maglev::plugin::BuildContext& context) const override {
    const auto& d = dynamic_cast<const PdDesign&>(design);
    const maglev::core::LinearModel& model = context.rig.model_linearization;
    if (context.rig.model != "ball" || model.state_count() != 3) {
      throw std::runtime_error("test_pd runs on a ball rig (voltage-input model [x, v, i]), not '" +
                               context.rig.model + "'");
    }
    // di/dt = -(R/L)·i + e/L about the operating point.
    const double inductance_h = 1.0 / model.B(2, 0);
    const double resistance_ohm = -model.A(2, 2) * inductance_h;
    if (d.current_loop_bandwidth_rad_s * inductance_h <= resistance_ohm) {
      throw std::runtime_error("current_loop_bandwidth_rad_s is below the coil's own R/L");
    }
    // Equilibrium: Kx·dx = Ki·di, so di/dx = −A(1,0)/A(1,2).
    const double current_per_gap_a_per_m = -model.A(1, 0) / model.A(1, 2);
    return std::make_unique<TestPd>(d, context.sample_period_s, context.voltage_limits,
                                    resistance_ohm, inductance_h, model.x_op(0), model.x_op(2),
                                    current_per_gap_a_per_m);
  }
};

}  // namespace

MAGLEV_CONTROLLER_PLUGIN(TestPdPlugin)
