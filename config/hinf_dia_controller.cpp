#include "config/hinf_dia_controller.h"

#include <cmath>
#include <stdexcept>

#include "config/linear_controllers.h"
#include "config/magnet_plate_type.h"
#include "core/current_command_controller.h"
#include "core/design/c2d.h"
#include "core/design/lti.h"
#include "core/rigid_plants/magnet_plate_plant.h"

namespace maglev::config {
namespace {

namespace des = core::design;

/// A number (every channel) or a list with one number per channel; each must pass `check`.
std::vector<double> number_or_list(YamlMap& design, std::string_view key, bool zero_allowed) {
  const YAML::Node node = design.node(key);
  const std::string path = design.key_path(key);
  auto read = [&](const YAML::Node& item, const std::string& at) {
    double value = 0.0;
    if (!item.IsScalar()) design.fail_at(item, at, "expected a number");
    try {
      value = item.as<double>();
    } catch (const YAML::Exception&) {
      design.fail_at(item, at, "expected a number, got '" + item.Scalar() + "'");
    }
    if (!std::isfinite(value) || (zero_allowed ? value < 0.0 : value <= 0.0)) {
      design.fail_at(item, at,
                     std::string("must be finite and ") + (zero_allowed ? ">= 0" : "> 0") +
                         ", got " + item.Scalar());
    }
    return value;
  };
  if (node.IsScalar()) return {read(node, path)};
  if (!node.IsSequence() || node.size() == 0) {
    design.fail(key, "expected a number or a non-empty list with one number per channel");
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    values.push_back(read(node[i], path + "[" + std::to_string(i) + "]"));
  }
  return values;
}

std::shared_ptr<const ControllerDesign> parse_hinf_dia(YamlMap& design) {
  auto spec = std::make_shared<HinfDiaDesign>();
  spec->disturbance_weight_gain = number_or_list(design, "disturbance_weight_gain", false);
  spec->disturbance_weight_pole_rad_s =
      number_or_list(design, "disturbance_weight_pole_rad_s", false);
  spec->noise_weight_m = number_or_list(design, "noise_weight_m", false);
  spec->position_weight_per_m = number_or_list(design, "position_weight_per_m", false);
  spec->velocity_weight_s_per_m = number_or_list(design, "velocity_weight_s_per_m", true);
  spec->control_weight_per_a = number_or_list(design, "control_weight_per_a", false);
  const YAML::Node gamma = design.node("gamma");
  if (gamma.IsMap()) {
    YamlMap search(gamma, design.file(), design.key_path("gamma"), design.line_of("gamma"));
    spec->gamma_low = search.positive_number("low");
    spec->gamma_high = search.positive_number("high");
    if (spec->gamma_high <= spec->gamma_low) {
      search.fail("high", "must be > low (" + format_number(spec->gamma_low) + ")");
    }
    spec->gamma_rel_tol = search.positive_number("rel_tol");
    if (spec->gamma_rel_tol >= 1.0) search.fail("rel_tol", "must be < 1");
    spec->gamma_factor = search.number("factor");
    if (!(spec->gamma_factor >= 1.0)) {
      search.fail("factor", "must be >= 1 (the design is at factor x gamma_opt), got " +
                                format_number(spec->gamma_factor));
    }
    search.finish();
  } else {
    spec->gamma = design.positive_number("gamma");
  }
  spec->dia_weight_n = design.optional_number("dia_weight_n");
  if (spec->dia_weight_n && !(*spec->dia_weight_n > 0.0)) {
    design.fail("dia_weight_n", "must be > 0 (N = nu*I must be positive definite)");
  }
  spec->discretise = design.text("discretise");
  if (spec->discretise != "zoh" && spec->discretise != "tustin") {
    design.fail("discretise", "expected zoh or tustin, got '" + spec->discretise + "'");
  }
  if (design.has("current_loop_bandwidth_rad_s")) {
    spec->current_loop_bandwidth_rad_s = design.positive_number("current_loop_bandwidth_rad_s");
  }
  return spec;
}

const core::MagnetPlateParameters& plate_of(const ControllerConfig& config, const RigConfig& rig) {
  if (rig.model != "magnet_plate") {
    throw config.error("rig",
                       "type 'hinf_dia' is designed per magnet of a 'magnet_plate' rig "
                       "(paper 001), the rig " +
                           rig.path.string() + " is '" + rig.model + "'");
  }
  return rig.plant_as<MagnetPlatePlantParameters>("magnet_plate").plate;
}

/// The entry of a one-or-per-channel list for channel c; ConfigError on a wrong length.
double channel_value(const ControllerConfig& config, const std::string& key,
                     const std::vector<double>& values, std::size_t c, std::size_t channels) {
  if (values.size() != 1 && values.size() != channels) {
    throw config.error(key, "has " + std::to_string(values.size()) + " entries, the rig has " +
                                std::to_string(channels) +
                                " channels (give one number for all, or one per channel)");
  }
  return values.size() == 1 ? values[0] : values[c];
}

/// The seeds README's generalized plant for one magnet (see HinfDiaDesign).
des::GeneralizedPlant generalized_plant(const core::LinearModel& magnet, double mass_kg,
                                        double wv_gain, double wv_pole, double ww, double theta1,
                                        double theta2, double rho) {
  des::GeneralizedPlant p;
  p.A = Eigen::MatrixXd::Zero(3, 3);
  p.A.topLeftCorner(2, 2) = magnet.A;
  p.A(1, 2) = 1.0 / mass_kg;  // C_v = 1: x_v is the force [N]
  p.A(2, 2) = -wv_pole;
  p.B1 = Eigen::MatrixXd::Zero(3, 2);
  p.B1(2, 1) = wv_gain;
  p.B2 = Eigen::MatrixXd::Zero(3, 1);
  p.B2.topRows(2) = magnet.B;
  p.C1 = Eigen::MatrixXd::Zero(3, 3);
  p.C1(0, 0) = theta1;
  p.C1(1, 1) = theta2;
  p.D11 = Eigen::MatrixXd::Zero(3, 2);
  p.D12 = Eigen::MatrixXd::Zero(3, 1);
  p.D12(2, 0) = rho;
  p.C2 = Eigen::MatrixXd::Zero(1, 3);
  p.C2(0, 0) = 1.0;
  p.D21 = Eigen::MatrixXd::Zero(1, 2);
  p.D21(0, 0) = ww;
  p.D22 = Eigen::MatrixXd::Zero(1, 1);
  return p;
}

des::HinfResult synthesise(const ControllerConfig& config, const HinfDiaDesign& spec,
                           const des::GeneralizedPlant& plant, std::size_t channel) {
  des::HinfOptions options;
  if (spec.dia_weight_n)
    options.dia_weight_N = *spec.dia_weight_n * Eigen::MatrixXd::Identity(3, 3);
  const std::string where = "channel " + std::to_string(channel) + ": ";
  des::HinfResult result;
  double gamma = 0.0;
  if (spec.gamma) {
    gamma = *spec.gamma;
    try {
      result = des::hinf_central(plant, gamma, options);
    } catch (const std::domain_error& e) {
      throw config.error("design.gamma",
                         where + "no H-infinity controller at gamma = " + format_number(gamma) +
                             " (below the optimum, or "
                             "a failed assumption): " +
                             e.what());
    } catch (const std::invalid_argument& e) {
      throw config.error("design", where + e.what());
    }
  } else {
    try {
      const des::HinfBisection b =
          des::hinf_bisect(plant, spec.gamma_low, spec.gamma_high, spec.gamma_rel_tol, options);
      gamma = spec.gamma_factor * b.gamma;
      result = spec.gamma_factor == 1.0 ? b.result : des::hinf_central(plant, gamma, options);
    } catch (const std::domain_error& e) {
      throw config.error("design.gamma", where + "bisection in [" + format_number(spec.gamma_low) +
                                             ", " + format_number(spec.gamma_high) +
                                             "] found no feasible gamma: " + e.what());
    } catch (const std::invalid_argument& e) {
      throw config.error("design.gamma", where + e.what());
    }
  }
  // hinf_central throws for the plant assumptions and (A1)–(A3); (A4) only qualifies the
  // controller as DIA, so it is the file's N that makes it a requirement.
  for (const des::HinfCondition* c :
       {&result.stabilisable_detectable, &result.rank_conditions, &result.a1_x_riccati,
        &result.a2_y_riccati, &result.a3_coupling}) {
    if (!c->passed) throw config.error("design.gamma", where + c->message);
  }
  if (spec.dia_weight_n && !result.a4_dia.passed) {
    throw config.error("design.dia_weight_n",
                       where + "(A4) fails at gamma = " + format_number(gamma) + " with N = " +
                           format_number(*spec.dia_weight_n) + "*I: " + result.a4_dia.message);
  }
  return result;
}

std::unique_ptr<core::Controller> build_hinf_dia(const ControllerConfig& config,
                                                 const RigConfig& rig) {
  const auto& spec = dynamic_cast<const HinfDiaDesign&>(*config.design);
  const core::MagnetPlateParameters& plate = plate_of(config, rig);
  const std::vector<HinfDiaChannel> channels = design_hinf_dia(config, rig);
  const auto n_ch = static_cast<Eigen::Index>(channels.size());
  // Block-diagonal: one decentralised law per magnet.
  Eigen::Index n = 0;
  for (const HinfDiaChannel& c : channels) n += c.result.Ak.rows();
  if (n > core::kMaxControllerStates) {
    throw config.error("design", "order " + std::to_string(n) + " exceeds the " +
                                     std::to_string(core::kMaxControllerStates) +
                                     " states a controller holds");
  }
  core::StateSpaceControllerConfig law;
  law.sample_period_s = config.sample_period_s;
  law.Ad = Eigen::MatrixXd::Zero(n, n);
  law.Bd = Eigen::MatrixXd::Zero(n, n_ch);
  law.Cd = Eigen::MatrixXd::Zero(n_ch, n);
  law.Dd = Eigen::MatrixXd::Zero(n_ch, n_ch);
  law.u_op = Eigen::VectorXd::Zero(n_ch);
  Eigen::Index at = 0;
  for (Eigen::Index c = 0; c < n_ch; ++c) {
    const des::HinfResult& k = channels[static_cast<std::size_t>(c)].result;
    const des::StateSpace continuous(k.Ak, k.Bk, k.Ck, k.Dk);
    const des::DiscreteStateSpace d = spec.discretise == "zoh"
                                          ? des::c2d_zoh(continuous, config.sample_period_s)
                                          : des::c2d_tustin(continuous, config.sample_period_s);
    const Eigen::Index nk = d.Ad.rows();
    law.Ad.block(at, at, nk, nk) = d.Ad;
    law.Bd.block(at, c, nk, 1) = d.Bd;
    law.Cd.block(c, at, 1, nk) = d.Cd;
    law.Dd(c, c) = d.Dd(0, 0);
    law.u_op[c] = channels[static_cast<std::size_t>(c)].operating_current_a;
    at += nk;
  }
  // The law's own clamp is the rig's current limit; the command is clamped again in volts.
  law.voltage_limits = {-rig.limits.current_max_a, rig.limits.current_max_a};
  core::CurrentCommandStage stage;
  stage.drive = rig.actuator;
  stage.coil_resistance_ohm = plate.coil_resistance_ohm;
  stage.voltage_limits = config.voltage_limits;
  if (const auto kc =
          software_current_loop_gain_v_per_a(config, rig, spec.current_loop_bandwidth_rad_s,
                                             plate.coil_resistance_ohm, plate.inductance_h)) {
    stage.current_loop_gain_v_per_a = *kc;
  }
  try {
    return std::make_unique<core::CurrentCommandController>(law, stage, "hinf_dia");
  } catch (const std::invalid_argument& e) {
    throw config.error("design", e.what());
  }
}

}  // namespace

std::vector<HinfDiaChannel> design_hinf_dia(const ControllerConfig& config, const RigConfig& rig) {
  const auto& spec = dynamic_cast<const HinfDiaDesign&>(*config.design);
  const core::MagnetPlateParameters& plate = plate_of(config, rig);
  const core::MagnetPlatePlant plant(plate, rig.actuator);
  const double gap_m = plate.operating_gap_m;
  const core::LinearModel magnet = plant.per_magnet_linearization(gap_m);
  const core::MagnetPlatePlant::MagnetVector currents = plant.equilibrium_currents_a(gap_m);
  const std::size_t channels = static_cast<std::size_t>(rig.channel_count());
  std::vector<HinfDiaChannel> out;
  for (std::size_t c = 0; c < channels; ++c) {
    const double weights[6] = {
        channel_value(config, "design.disturbance_weight_gain", spec.disturbance_weight_gain, c,
                      channels),
        channel_value(config, "design.disturbance_weight_pole_rad_s",
                      spec.disturbance_weight_pole_rad_s, c, channels),
        channel_value(config, "design.noise_weight_m", spec.noise_weight_m, c, channels),
        channel_value(config, "design.position_weight_per_m", spec.position_weight_per_m, c,
                      channels),
        channel_value(config, "design.velocity_weight_s_per_m", spec.velocity_weight_s_per_m, c,
                      channels),
        channel_value(config, "design.control_weight_per_a", spec.control_weight_per_a, c,
                      channels)};
    HinfDiaChannel channel;
    channel.plant = generalized_plant(magnet, plate.per_magnet_mass_kg(), weights[0], weights[1],
                                      weights[2], weights[3], weights[4], weights[5]);
    channel.operating_current_a = currents[static_cast<Eigen::Index>(c)];
    // The magnets are identical and share the quarter-mass model: equal weights, one synthesis.
    bool reused = false;
    for (const HinfDiaChannel& done : out) {
      if (done.plant.A == channel.plant.A && done.plant.B1 == channel.plant.B1 &&
          done.plant.C1 == channel.plant.C1 && done.plant.D12 == channel.plant.D12 &&
          done.plant.D21 == channel.plant.D21) {
        channel.result = done.result;
        reused = true;
        break;
      }
    }
    if (!reused) channel.result = synthesise(config, spec, channel.plant, c);
    out.push_back(std::move(channel));
  }
  return out;
}

ControllerType hinf_dia_controller_type() {
  return ControllerType{"hinf_dia",
                        "paper 001 H-infinity DIA controller, one central controller per magnet",
                        &parse_hinf_dia, &build_hinf_dia};
}

}  // namespace maglev::config
