#include "tools/review/sensitivity_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include "config/controller_registry.h"
#include "core/design/c2d.h"
#include "core/design/lti.h"

namespace maglev::review {
namespace {

using Complex = std::complex<double>;

constexpr std::size_t kWarmUpSamples = 200;
constexpr std::size_t kSettledSamples = 2000;
constexpr double kSettledFraction = 1e-10;

// Small enough that no shipped law comes near its clamp, large enough that the difference of two
// runs keeps ~9 significant digits.
constexpr double kGapImpulse_m = 1e-7;
constexpr double kCurrentImpulse_a = 1e-5;

}  // namespace

ControllerResponse::ControllerResponse(const Factory& make, const core::PlantSignals& operating,
                                       std::size_t max_samples) {
  std::unique_ptr<core::Controller> probe = make();
  channels_ = probe->channel_count();
  ts_ = probe->sample_period_s();
  const auto m = static_cast<std::size_t>(channels_);
  const core::VoltageLimits limits = probe->voltage_limits();
  for (std::size_t input = 0; input < 2 * m; ++input) {
    const bool is_current = input >= m;
    const std::size_t c = input % m;
    const double delta = is_current ? kCurrentImpulse_a : kGapImpulse_m;
    std::unique_ptr<core::Controller> base = make(), kicked = make();
    base->reset();
    kicked->reset();
    core::PlantSignals sb = operating, sk = operating;
    std::array<double, core::kMaxChannels> ub{}, uk{};
    std::vector<double> h;
    double peak = 0.0;
    std::size_t quiet = 0, n = 0;
    bool settled = false;
    for (std::size_t k = 0; k < kWarmUpSamples + max_samples; ++k) {
      sb.seq = sk.seq = k;
      sb.t_s = sk.t_s = static_cast<double>(k) * ts_;
      if (k == kWarmUpSamples) {
        (is_current ? sk.coil_current_a : sk.gap_m)[c] += delta;
      } else if (k == kWarmUpSamples + 1) {
        (is_current ? sk.coil_current_a : sk.gap_m)[c] -= delta;
      }
      base->track(sb);
      kicked->track(sk);
      base->step(sb, std::span<double>(ub.data(), m));
      kicked->step(sk, std::span<double>(uk.data(), m));
      // As in the loop: the applied voltage of the next tick is this answer, so track() of an
      // active, unclamped law changes nothing.
      for (std::size_t o = 0; o < m; ++o) {
        sb.applied_voltage_v[o] = ub[o];
        sk.applied_voltage_v[o] = uk[o];
      }
      if (k < kWarmUpSamples) continue;
      double change = 0.0;
      for (std::size_t o = 0; o < m; ++o) {
        if (uk[o] <= limits.min_v || uk[o] >= limits.max_v || ub[o] <= limits.min_v ||
            ub[o] >= limits.max_v) {
          throw std::runtime_error(
              "the controller's output reached its voltage limit at the operating point: its "
              "linear response cannot be measured");
        }
        const double value = (uk[o] - ub[o]) / delta;
        if (!std::isfinite(value))
          throw std::runtime_error("the controller's output is not finite");
        peak = std::max(peak, std::abs(value));
        if (n > 0) change = std::max(change, std::abs(value - h[(n - 1) * m + o]));
        h.push_back(value);
      }
      ++n;
      quiet = (n > 1 && change <= kSettledFraction * peak) ? quiet + 1 : 0;
      if (quiet >= kSettledSamples) {
        settled = true;
        break;
      }
    }
    if (!settled && peak > 0.0) {
      throw std::runtime_error("the controller's impulse response does not settle within " +
                               std::to_string(static_cast<double>(max_samples) * ts_) +
                               " s (an unstable or very slow law)");
    }
    Impulse impulse;
    impulse.tail.assign(m, 0.0);
    for (std::size_t o = 0; o < m; ++o) impulse.tail[o] = h[(n - 1) * m + o];
    // Beyond the last sample that still differs from the tail, h − tail is zero: drop it.
    std::size_t used = 0;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t o = 0; o < m; ++o) {
        h[i * m + o] -= impulse.tail[o];
        if (std::abs(h[i * m + o]) > 1e-14 * peak) used = i + 1;
      }
    }
    h.resize(used * m);
    impulse.h = std::move(h);
    impulse.length = used;
    if (is_current && peak > 0.0) uses_current_ = true;
    length_ = std::max(length_, n);
    inputs_.push_back(std::move(impulse));
  }
}

Eigen::MatrixXcd ControllerResponse::at(double omega_rad_s) const {
  const auto m = static_cast<std::size_t>(channels_);
  Eigen::MatrixXcd k = Eigen::MatrixXcd::Zero(channels_, 2 * channels_);
  const Complex w = std::polar(1.0, -omega_rad_s * ts_);  // z⁻¹ on the unit circle
  const Complex step = 1.0 / (1.0 - w);
  for (std::size_t j = 0; j < inputs_.size(); ++j) {
    const Impulse& in = inputs_[j];
    Complex power = 1.0;
    std::vector<Complex> sum(m, 0.0);
    for (std::size_t n = 0; n < in.length; ++n) {
      for (std::size_t o = 0; o < m; ++o) sum[o] += in.h[n * m + o] * power;
      power *= w;
    }
    for (std::size_t o = 0; o < m; ++o) {
      k(static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(j)) = sum[o] + in.tail[o] * step;
    }
  }
  return k;
}

namespace {

/// The state that is channel c's coil current: driven by input c alone and depending on no other
/// state (L·di/dt = e − R·i, or a current amplifier's di/dt = ω_a·(G·u − i)).
std::optional<Eigen::Index> current_state(const core::LinearModel& model, Eigen::Index c) {
  for (Eigen::Index r = 0; r < model.A.rows(); ++r) {
    bool only_self = model.B(r, c) != 0.0;
    for (Eigen::Index j = 0; only_self && j < model.A.cols(); ++j) {
      if (j != r && model.A(r, j) != 0.0) only_self = false;
    }
    for (Eigen::Index j = 0; only_self && j < model.B.cols(); ++j) {
      if (j != c && model.B(r, j) != 0.0) only_self = false;
    }
    if (only_self) return r;
  }
  return std::nullopt;
}

}  // namespace

SensitivityPrediction predict_sensitivity(const config::RigConfig& rig,
                                          const config::ControllerConfig& controller, int channel,
                                          const std::vector<double>& line_frequencies_hz,
                                          double curve_low_hz) {
  const core::LinearModel model = config::linearize_rig(rig);
  const Eigen::Index m = model.input_count();
  if (model.output_count() != m) {
    throw std::runtime_error("the rig's linearisation must have one gap output per input");
  }
  if (channel < 0 || channel >= m) {
    throw std::runtime_error("channel " + std::to_string(channel) + " is not on the rig (" +
                             std::to_string(m) + " channel(s))");
  }
  // The measured outputs the law may read: the gaps, then the coil currents.
  const Eigen::Index n = model.state_count();
  Eigen::MatrixXd c_out = Eigen::MatrixXd::Zero(2 * m, n);
  c_out.topRows(m) = model.C;
  Eigen::VectorXd y_op = model.C * model.x_op;
  std::vector<bool> has_current(static_cast<std::size_t>(m), false);
  core::PlantSignals operating;
  operating.channel_count = static_cast<int>(m);
  for (Eigen::Index c = 0; c < m; ++c) {
    operating.gap_m[c] = y_op[c];
    operating.reference_m[c] = y_op[c];
    operating.applied_voltage_v[c] = model.u_op[c];
    if (const auto r = current_state(model, c)) {
      c_out(m + c, *r) = 1.0;
      operating.coil_current_a[c] = model.x_op[*r];
      has_current[static_cast<std::size_t>(c)] = true;
    }
  }
  const ControllerResponse law([&] { return config::make_controller(controller, rig); }, operating);
  if (law.channel_count() != m) {
    throw std::runtime_error("the controller has " + std::to_string(law.channel_count()) +
                             " channel(s), the rig " + std::to_string(m));
  }
  if (law.uses_current() &&
      std::find(has_current.begin(), has_current.end(), false) != has_current.end()) {
    throw std::runtime_error(
        "the controller reads the coil current, but the rig's linearisation has no current "
        "state for every channel");
  }
  const core::design::DiscreteStateSpace plant = core::design::c2d_zoh(
      core::design::StateSpace(model.A, model.B, c_out, Eigen::MatrixXd::Zero(2 * m, m)),
      rig.sample_period_s);
  const double ts = rig.sample_period_s;
  const auto sensitivity = [&](double omega_rad_s) {
    const Eigen::MatrixXcd p = core::design::frequency_response(plant, omega_rad_s);
    const Complex delay = std::polar(1.0, -omega_rad_s * ts);
    const Eigen::MatrixXcd loop = delay * law.at(omega_rad_s) * p;  // z⁻¹·K·P, m × m
    const Eigen::MatrixXcd s = (Eigen::MatrixXcd::Identity(m, m) - loop)
                                   .partialPivLu()
                                   .solve(Eigen::MatrixXcd::Identity(m, m));
    return s(channel, channel);
  };
  SensitivityPrediction out;
  out.channel = channel;
  out.controller_samples = law.length();
  core::design::MarginOptions grid;
  grid.omega_min_rad_s = 2.0 * std::numbers::pi * 0.1;
  grid.omega_max_rad_s = 0.999 * std::numbers::pi / ts;
  grid.points_per_decade = 100;
  out.margins = core::design::stability_margins(
      [&](double omega_rad_s) { return 1.0 / sensitivity(omega_rad_s) - 1.0; }, grid);
  for (const double f_hz : line_frequencies_hz) {
    out.lines.push_back({f_hz, sensitivity(2.0 * std::numbers::pi * f_hz)});
  }
  const double nyquist_hz = 0.5 / ts, low_hz = std::clamp(curve_low_hz, 1e-3, 0.5 * nyquist_hz);
  constexpr int kCurvePoints = 300;
  for (int i = 0; i < kCurvePoints; ++i) {
    const double f_hz =
        low_hz * std::pow(0.999 * nyquist_hz / low_hz, i / double(kCurvePoints - 1));
    out.curve.push_back({f_hz, sensitivity(2.0 * std::numbers::pi * f_hz)});
  }
  return out;
}

}  // namespace maglev::review
