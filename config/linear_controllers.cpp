#include "config/linear_controllers.h"

#include <cmath>
#include <stdexcept>

#include "core/design/c2d.h"
#include "core/design/lti.h"
#include "core/pid_controller.h"
#include "core/state_space_controller.h"

namespace maglev::config {
namespace {

double scalar_number(YamlMap& design, const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) design.fail_at(node, path, "expected a number");
  double value = 0.0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    design.fail_at(node, path, "expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(value)) design.fail_at(node, path, "must be finite");
  return value;
}

/// A number (the same for every channel) or a list with one number per channel.
std::vector<double> number_or_list(YamlMap& design, std::string_view key) {
  const YAML::Node node = design.node(key);
  const std::string path = design.key_path(key);
  if (node.IsScalar()) return {scalar_number(design, node, path)};
  if (!node.IsSequence() || node.size() == 0) {
    design.fail(key, "expected a number or a non-empty list with one number per channel");
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    values.push_back(scalar_number(design, node[i], path + "[" + std::to_string(i) + "]"));
  }
  return values;
}

BiasSpec parse_bias(YamlMap& design) {
  const bool has_bias = design.has("bias");
  const bool has_bias_v = design.has("bias_v");
  if (has_bias == has_bias_v) {
    design.fail(has_bias ? "bias_v" : "",
                "give exactly one of bias: equilibrium (the rig's operating voltage) and bias_v "
                "[V] (a number, or one per channel)");
  }
  BiasSpec spec;
  if (has_bias) {
    const std::string value = design.text("bias");
    if (value != "equilibrium") {
      design.fail("bias", "the only named bias is 'equilibrium', got '" + value +
                              "' (give a voltage as bias_v)");
    }
    spec.equilibrium = true;
  } else {
    spec.bias_v = number_or_list(design, "bias_v");
  }
  return spec;
}

std::size_t rig_channel_count(const RigConfig& rig) { return rig.channels.size(); }

/// One value per channel from a one-or-per-channel list; ConfigError on a wrong length.
std::vector<double> per_channel(const ControllerConfig& config, const std::string& key,
                                const std::vector<double>& values, std::size_t channels) {
  if (values.size() == 1) return std::vector<double>(channels, values[0]);
  if (values.size() != channels) {
    throw config.error(key, "has " + std::to_string(values.size()) + " entries, the rig has " +
                                std::to_string(channels) +
                                " channels (give one number for all, or one per channel)");
  }
  return values;
}

std::vector<double> bias_per_channel(const ControllerConfig& config, const RigConfig& rig,
                                     const BiasSpec& bias) {
  const std::size_t channels = rig_channel_count(rig);
  if (bias.equilibrium) return rig_operating_voltage_v(config, rig);
  return per_channel(config, "design.bias_v", bias.bias_v, channels);
}

std::shared_ptr<const ControllerDesign> parse_pid(YamlMap& design) {
  auto pid = std::make_shared<PidDesign>();
  pid->kp_v_per_m = number_or_list(design, "kp_v_per_m");
  pid->ki_v_per_m_s = number_or_list(design, "ki_v_per_m_s");
  pid->kd_v_s_per_m = number_or_list(design, "kd_v_s_per_m");
  pid->derivative_filter_s = design.positive_number("derivative_filter_s");
  pid->anti_windup_per_s = design.positive_number("anti_windup_per_s", true);
  pid->bias = parse_bias(design);
  return pid;
}

std::unique_ptr<core::Controller> build_pid(const ControllerConfig& config, const RigConfig& rig) {
  const auto& pid = dynamic_cast<const PidDesign&>(*config.design);
  const std::size_t channels = rig_channel_count(rig);
  if (channels < 1 || channels > static_cast<std::size_t>(core::kMaxChannels)) {
    throw config.error("rig", "the rig has " + std::to_string(channels) +
                                  " channels, the PID takes 1.." +
                                  std::to_string(core::kMaxChannels));
  }
  if (pid.derivative_filter_s < config.sample_period_s) {
    throw config.error("design.derivative_filter_s",
                       "must be >= sample_period_s (" + format_number(config.sample_period_s) +
                           "), got " + format_number(pid.derivative_filter_s));
  }
  if (pid.anti_windup_per_s * config.sample_period_s > 1.0 + 1e-12) {
    throw config.error("design.anti_windup_per_s",
                       "must be <= 1/sample_period_s (" +
                           format_number(1.0 / config.sample_period_s) +
                           " 1/s: more than a full correction per sample oscillates), got " +
                           format_number(pid.anti_windup_per_s));
  }
  const auto kp = per_channel(config, "design.kp_v_per_m", pid.kp_v_per_m, channels);
  const auto ki = per_channel(config, "design.ki_v_per_m_s", pid.ki_v_per_m_s, channels);
  const auto kd = per_channel(config, "design.kd_v_s_per_m", pid.kd_v_s_per_m, channels);
  const auto bias = bias_per_channel(config, rig, pid.bias);
  core::PidControllerConfig law;
  law.sample_period_s = config.sample_period_s;
  law.channel_count = static_cast<int>(channels);
  for (std::size_t c = 0; c < channels; ++c) {
    law.gains[c] = core::PidGains{kp[c], ki[c], kd[c]};
    law.bias_v[c] = bias[c];
  }
  law.derivative_time_constant_s = pid.derivative_filter_s;
  law.anti_windup_gain_per_s = pid.anti_windup_per_s;
  law.voltage_limits = config.voltage_limits;
  try {
    return std::make_unique<core::PidController>(law);
  } catch (const std::invalid_argument& e) {
    throw config.error("design", e.what());
  }
}

std::shared_ptr<const ControllerDesign> parse_state_space(YamlMap& design) {
  auto ss = std::make_shared<StateSpaceDesign>();
  if (design.has("Ad")) {
    ss->A = parse_matrix(design, "Ad");
    ss->B = parse_matrix(design, "Bd");
    ss->C = parse_matrix(design, "Cd");
    ss->D = parse_matrix(design, "Dd");
  } else {
    if (!design.has("A")) {
      design.fail("",
                  "give the discrete law as Ad, Bd, Cd, Dd, or a continuous one as A, B, C, "
                  "D with discretise: zoh | tustin");
    }
    ss->A = parse_matrix(design, "A");
    ss->B = parse_matrix(design, "B");
    ss->C = parse_matrix(design, "C");
    ss->D = parse_matrix(design, "D");
    const std::string method = design.text("discretise");
    if (method != "zoh" && method != "tustin") {
      design.fail("discretise", "expected zoh or tustin, got '" + method + "'");
    }
    ss->discretise = method;
    if (const auto w = design.optional_number("prewarp_rad_s")) {
      if (method != "tustin" || *w <= 0.0) {
        design.fail("prewarp_rad_s", "only with discretise: tustin, and > 0");
      }
      ss->prewarp_rad_s = *w;
    }
  }
  ss->bias = parse_bias(design);
  return ss;
}

std::unique_ptr<core::Controller> build_state_space(const ControllerConfig& config,
                                                    const RigConfig& rig) {
  const auto& ss = dynamic_cast<const StateSpaceDesign&>(*config.design);
  const bool continuous = ss.discretise.has_value();
  const std::string a_key = continuous ? "design.A" : "design.Ad";
  core::StateSpaceControllerConfig law;
  law.sample_period_s = config.sample_period_s;
  try {
    if (continuous) {
      const core::design::StateSpace sys(ss.A, ss.B, ss.C, ss.D);
      const core::design::DiscreteStateSpace d =
          *ss.discretise == "zoh"
              ? core::design::c2d_zoh(sys, config.sample_period_s)
              : core::design::c2d_tustin(sys, config.sample_period_s, ss.prewarp_rad_s);
      law.Ad = d.Ad;
      law.Bd = d.Bd;
      law.Cd = d.Cd;
      law.Dd = d.Dd;
    } else {
      // Same shape checks as the continuous path, with messages naming the matrices.
      const core::design::DiscreteStateSpace d(ss.A, ss.B, ss.C, ss.D, config.sample_period_s);
      law.Ad = d.Ad;
      law.Bd = d.Bd;
      law.Cd = d.Cd;
      law.Dd = d.Dd;
    }
  } catch (const std::exception& e) {
    throw config.error(a_key, e.what());
  }
  const auto channels = static_cast<Eigen::Index>(rig_channel_count(rig));
  if (law.Cd.rows() != channels || law.Bd.cols() != channels) {
    throw config.error(continuous ? "design.C" : "design.Cd",
                       "the law has " + std::to_string(law.Bd.cols()) + " inputs and " +
                           std::to_string(law.Cd.rows()) + " outputs, the rig has " +
                           std::to_string(channels) + " channels (one gap in, one coil out each)");
  }
  if (law.Ad.rows() > core::kMaxControllerStates) {
    throw config.error(a_key, "order " + std::to_string(law.Ad.rows()) + " exceeds the " +
                                  std::to_string(core::kMaxControllerStates) +
                                  " states a state_space controller holds");
  }
  const auto bias = bias_per_channel(config, rig, ss.bias);
  law.u_op = Eigen::Map<const Eigen::VectorXd>(bias.data(), static_cast<Eigen::Index>(bias.size()));
  law.voltage_limits = config.voltage_limits;
  try {
    return std::make_unique<core::StateSpaceController>(law);
  } catch (const std::invalid_argument& e) {
    throw config.error("design", e.what());
  }
}

}  // namespace

Eigen::MatrixXd parse_matrix(YamlMap& design, std::string_view key) {
  const YAML::Node node = design.node(key);
  const std::string path = design.key_path(key);
  if (!node.IsSequence()) {
    design.fail(key, "expected a matrix as a list of rows, e.g. [[1, 0], [0, 1]]");
  }
  if (node.size() == 0) return Eigen::MatrixXd(0, 0);
  const std::size_t rows = node.size();
  std::size_t cols = 0;
  Eigen::MatrixXd m;
  for (std::size_t i = 0; i < rows; ++i) {
    const YAML::Node row = node[i];
    const std::string row_path = path + "[" + std::to_string(i) + "]";
    if (!row.IsSequence()) design.fail_at(row, row_path, "expected a row (a list of numbers)");
    if (i == 0) {
      cols = row.size();
      m.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    } else if (row.size() != cols) {
      design.fail_at(
          row, row_path,
          "has " + std::to_string(row.size()) + " entries, row 0 has " + std::to_string(cols));
    }
    for (std::size_t j = 0; j < cols; ++j) {
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          scalar_number(design, row[j], row_path + "[" + std::to_string(j) + "]");
    }
  }
  return m;
}

std::vector<std::complex<double>> parse_stable_poles(YamlMap& design, std::string_view key,
                                                     std::string_view example) {
  const YAML::Node poles = design.node(key);
  const std::string path = design.key_path(key);
  if (!poles.IsSequence() || poles.size() == 0) {
    design.fail(key, "expected a list of [re, im] pairs [rad/s], e.g. " + std::string(example));
  }
  std::vector<std::complex<double>> out;
  for (std::size_t i = 0; i < poles.size(); ++i) {
    const YAML::Node pole = poles[i];
    const std::string item = path + "[" + std::to_string(i) + "]";
    if (!pole.IsSequence() || pole.size() != 2 || !pole[0].IsScalar() || !pole[1].IsScalar()) {
      design.fail_at(pole, item, "expected a pair [re, im] [rad/s]");
    }
    std::complex<double> p;
    try {
      p = {pole[0].as<double>(), pole[1].as<double>()};
    } catch (const YAML::Exception&) {
      design.fail_at(pole, item, "expected two numbers [re, im]");
    }
    if (!std::isfinite(p.real()) || !std::isfinite(p.imag())) {
      design.fail_at(pole, item, "must be finite");
    }
    if (p.real() >= 0.0) {
      design.fail_at(pole, item,
                     "must have a negative real part (a stable closed loop), got re = " +
                         format_number(p.real()));
    }
    out.push_back(p);
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out[i].imag() == 0.0) continue;
    std::size_t conjugates = 0, copies = 0;
    for (const std::complex<double>& q : out) {
      if (q == std::conj(out[i])) ++conjugates;
      if (q == out[i]) ++copies;
    }
    if (conjugates != copies) {
      design.fail_at(poles[i], path + "[" + std::to_string(i) + "]",
                     "complex poles must come in conjugate pairs (the design is real): add [" +
                         format_number(out[i].real()) + ", " + format_number(-out[i].imag()) + "]");
    }
  }
  return out;
}

std::optional<double> software_current_loop_gain_v_per_a(const ControllerConfig& config,
                                                         const RigConfig& rig,
                                                         std::optional<double> bandwidth_rad_s,
                                                         double coil_resistance_ohm,
                                                         double inductance_h) {
  if (rig.actuator.kind != core::DriveKind::kVoltage) {
    if (bandwidth_rad_s) {
      throw config.error("design.current_loop_bandwidth_rad_s",
                         "the rig " + rig.path.string() +
                             " has a current amplifier, which closes the current loop itself: "
                             "remove this key");
    }
    return std::nullopt;
  }
  if (!bandwidth_rad_s) {
    throw config.error("design", "the rig " + rig.path.string() +
                                     " drives its coils by voltage: give "
                                     "current_loop_bandwidth_rad_s [rad/s] for the software "
                                     "current loop");
  }
  const double kc = *bandwidth_rad_s * inductance_h - coil_resistance_ohm;
  if (!(kc > 0.0)) {
    throw config.error("design.current_loop_bandwidth_rad_s",
                       "must exceed the coil's own R/L = " +
                           format_number(coil_resistance_ohm / inductance_h) + " rad/s");
  }
  return kc;
}

std::vector<double> rig_operating_voltage_v(const ControllerConfig& config, const RigConfig& rig) {
  // The command that holds the body at the operating gaps, through the rig's actuator (a coil
  // voltage R·I, or I/G for a current amplifier), from the model's own linearisation.
  const core::LinearModel lin = linearize_rig(rig);
  if (lin.u_op.size() != rig.channel_count()) {
    throw config.error("design.bias", "the rig " + rig.path.string() + " ('" + rig.model +
                                          "') gives no operating command; give bias_v instead");
  }
  return std::vector<double>(lin.u_op.data(), lin.u_op.data() + lin.u_op.size());
}

ControllerType pid_controller_type() {
  return ControllerType{"pid",
                        "decentralised PID on the gap error, voltage output, back-calculation "
                        "anti-windup",
                        &parse_pid, &build_pid};
}

ControllerType state_space_controller_type() {
  return ControllerType{"state_space",
                        "discrete state-space law on the gap error (e.g. written by maglev-design)",
                        &parse_state_space, &build_state_space};
}

}  // namespace maglev::config
