#include "tools/design/hinf_design.h"

#include <sstream>
#include <stdexcept>
#include <vector>

#include "config/controller_registry.h"
#include "config/hinf_dia_controller.h"
#include "config/linear_controllers.h"
#include "config/magnet_plate_type.h"
#include "core/design/c2d.h"
#include "core/rigid_plants/magnet_plate_plant.h"
#include "tools/design/report_format.h"

namespace maglev::design_tool {
namespace {

using Eigen::MatrixXd;
namespace des = core::design;

/// MagnetPlatePlant::StateVector is [z, α, β, ż, α̇, β̇, i0..i3]: the coil currents start here,
/// in linearize_command() for either drive kind.
constexpr Eigen::Index kFirstCurrentState = 6;

std::string values_yaml(const std::vector<double>& v) {
  if (v.size() == 1) return number(v[0]);
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i == 0 ? "" : ", ") + number(v[i]);
  return out + "]";
}

std::string condition_line(const char* name, const des::HinfCondition& c) {
  return std::string("  ") + name + (c.passed ? " passed: " : " FAILED: ") + c.message +
         " (value " + short_number(c.value) + ")\n";
}

/// The law as the rig runs it: per magnet i_ref − I = K_d·(y − r) (K(s) discretised as the
/// registry does), then the power stage of CurrentCommandController: e − R·I = (R + Kc)·(i_ref − I)
/// − Kc·(i − I) on a voltage-driven coil, u − I/G = (i_ref − I)/G on a current amplifier. Input
/// [gaps; coil currents], output the commands.
des::DiscreteStateSpace rig_law(const config::ControllerConfig& config,
                                const config::RigConfig& rig, const config::HinfDiaDesign& spec,
                                const std::vector<config::HinfDiaChannel>& channels) {
  const core::MagnetPlateParameters& plate =
      rig.plant_as<config::MagnetPlatePlantParameters>("magnet_plate").plate;
  const auto m = static_cast<Eigen::Index>(channels.size());
  std::vector<des::DiscreteStateSpace> laws;
  Eigen::Index n = 0;
  for (const config::HinfDiaChannel& c : channels) {
    const des::StateSpace k(c.result.Ak, c.result.Bk, c.result.Ck, c.result.Dk);
    laws.push_back(spec.discretise == "zoh" ? des::c2d_zoh(k, rig.sample_period_s)
                                            : des::c2d_tustin(k, rig.sample_period_s));
    n += laws.back().Ad.rows();
  }
  double stage_gain = 0.0, current_feedback = 0.0;
  if (const auto kc = config::software_current_loop_gain_v_per_a(
          config, rig, spec.current_loop_bandwidth_rad_s, plate.coil_resistance_ohm,
          plate.inductance_h)) {
    stage_gain = plate.coil_resistance_ohm + *kc;
    current_feedback = -*kc;
  } else {
    stage_gain = 1.0 / rig.actuator.transconductance_a_per_v;
  }
  MatrixXd ad = MatrixXd::Zero(n, n), bd = MatrixXd::Zero(n, 2 * m), cd = MatrixXd::Zero(m, n),
           dd = MatrixXd::Zero(m, 2 * m);
  Eigen::Index at = 0;
  for (Eigen::Index c = 0; c < m; ++c) {
    const des::DiscreteStateSpace& k = laws[static_cast<std::size_t>(c)];
    const Eigen::Index nk = k.Ad.rows();
    ad.block(at, at, nk, nk) = k.Ad;
    bd.block(at, c, nk, 1) = k.Bd;
    cd.block(c, at, 1, nk) = stage_gain * k.Cd;
    dd(c, c) = stage_gain * k.Dd(0, 0);
    dd(c, m + c) = current_feedback;
    at += nk;
  }
  return des::DiscreteStateSpace(ad, bd, cd, dd, rig.sample_period_s);
}

}  // namespace

YamlDesignResult design_hinf(const config::RigConfig& rig, config::YamlMap& root,
                             const DesignHeader& header, const std::filesystem::path& design_file,
                             const std::filesystem::path& out_file) {
  const config::ControllerType* type = config::find_controller_type("hinf_dia");
  if (type == nullptr) throw std::logic_error("the controller registry has no hinf_dia type");
  YAML::Node block = root.node("design");
  if (!block.IsMap()) root.fail("design", "expected the hinf_dia design keys (README.md)");
  if (block["gamma"] && block["gamma"].IsScalar() && block["gamma"].Scalar() == "bisection") {
    YAML::Node search;
    search["low"] = 1e-3;
    search["high"] = 1e3;
    search["rel_tol"] = 1e-3;
    search["factor"] = 1.1;
    block["gamma"] = search;
  }
  config::YamlMap design(block, root.file(), "design", root.line_of("design"));
  config::ControllerConfig config;
  config.path = design_file;
  config.id = header.id;
  config.type = "hinf_dia";
  config.rig_path = rig.path;
  config.sample_period_s = rig.sample_period_s;
  config.voltage_limits = {rig.limits.voltage_min_v, rig.limits.voltage_max_v};
  config.design = type->parse_design(design);
  design.finish();
  root.finish();
  root.export_lines(config.key_lines);
  design.export_lines(config.key_lines);
  const auto& spec = dynamic_cast<const config::HinfDiaDesign&>(*config.design);

  const std::vector<config::HinfDiaChannel> channels = config::design_hinf_dia(config, rig);
  const des::DiscreteStateSpace law = rig_law(config, rig, spec, channels);
  core::LinearModel measured = config::linearize_rig(rig);
  const auto m = static_cast<Eigen::Index>(channels.size());
  const MatrixXd gaps = measured.C;
  measured.C = MatrixXd::Zero(2 * m, measured.A.rows());
  measured.C.topRows(m) = gaps;
  for (Eigen::Index c = 0; c < m; ++c) measured.C(m + c, kFirstCurrentState + c) = 1.0;
  const CoupledLoop coupled = analyse_coupled_loop(measured, law);

  std::ostringstream report;
  report << "maglev-design: " << header.id << " on " << rig.path.string() << " (" << rig.model
         << ", " << m << " channels, Ts = " << short_number(rig.sample_period_s) << " s)\n"
         << "method: hinf_dia, paper 001 central H-infinity controller per magnet on its "
            "quarter-mass model (config/hinf_dia_controller.h), "
         << spec.discretise << " at Ts\n";
  std::vector<bool> reported(channels.size(), false);
  for (std::size_t c = 0; c < channels.size(); ++c) {
    if (reported[c]) continue;
    std::string names;
    for (std::size_t k = c; k < channels.size(); ++k) {
      if (!reported[k] && channels[k].result.Ak == channels[c].result.Ak &&
          channels[k].result.Bk == channels[c].result.Bk &&
          channels[k].result.Ck == channels[c].result.Ck &&
          channels[k].result.Dk == channels[c].result.Dk) {
        names += (names.empty() ? "" : ", ") + rig.channels[k];
        reported[k] = true;
      }
    }
    const des::HinfResult& r = channels[c].result;
    report << "--- channel " << names << "\n";
    if (spec.gamma) {
      report << "gamma: " << short_number(r.gamma) << " (given)\n";
    } else {
      report << "gamma: " << short_number(r.gamma) << " = " << short_number(spec.gamma_factor)
             << " x gamma_opt, gamma_opt = " << short_number(r.gamma / spec.gamma_factor)
             << " found by bisection in [" << short_number(spec.gamma_low) << ", "
             << short_number(spec.gamma_high) << "], rel_tol " << short_number(spec.gamma_rel_tol)
             << "\n";
    }
    report << "conditions:\n"
           << condition_line("plant", r.stabilisable_detectable)
           << condition_line("ranks", r.rank_conditions) << condition_line("(A1)", r.a1_x_riccati)
           << condition_line("(A2)", r.a2_y_riccati) << condition_line("(A3)", r.a3_coupling)
           << condition_line("(A4)", r.a4_dia)
           << "operating current: " << short_number(channels[c].operating_current_a) << " A\n"
           << text_matrix("Ak", r.Ak) << text_matrix("Bk", r.Bk) << text_matrix("Ck", r.Ck)
           << text_matrix("Dk (K(s): u = +K y, gap deviation [m] -> current [A])", r.Dk)
           << text_poles("K(s) poles", r.Ak.eigenvalues())
           << text_poles("continuous design loop poles (generalized plant and K)",
                         r.closed_loop_poles);
  }
  report << "--- all channels together, K through the "
         << (rig.actuator.kind == core::DriveKind::kVoltage ? "software current loop"
                                                            : "current amplifier")
         << "\n"
         << coupled_loop_text(rig, coupled);
  require_stable(report.str(), coupled);

  const auto& lim = rig.limits;
  std::ostringstream yaml;
  yaml << "# Written by maglev-design from " << design_file.filename().string()
       << ": paper 001 H-infinity DIA controller per magnet, gamma = "
       << short_number(channels[0].result.gamma)
       << ".\n# (A1)-(A4) are checked again at load. Coupled sampled loop: spectral radius "
       << short_number(coupled.spectral_radius_of_the_rest) << ". Regenerate rather than edit.\n\n"
       << "id: " << header.id << "\n"
       << "type: hinf_dia\n"
       << "description: "
       << (header.description ? *header.description : std::string("maglev-design H-infinity DIA"))
       << "\n"
       << "rig: " << rig_reference(rig, out_file).generic_string() << "\n"
       << "sample_period_s: " << number(rig.sample_period_s) << "\n\n"
       << "limits:\n"
       << "  voltage_min_v: " << number(lim.voltage_min_v) << "\n"
       << "  voltage_max_v: " << number(lim.voltage_max_v) << "\n\n"
       << "design:\n"
       << "  disturbance_weight_gain: " << values_yaml(spec.disturbance_weight_gain) << "\n"
       << "  disturbance_weight_pole_rad_s: " << values_yaml(spec.disturbance_weight_pole_rad_s)
       << "\n"
       << "  noise_weight_m: " << values_yaml(spec.noise_weight_m) << "\n"
       << "  position_weight_per_m: " << values_yaml(spec.position_weight_per_m) << "\n"
       << "  velocity_weight_s_per_m: " << values_yaml(spec.velocity_weight_s_per_m) << "\n"
       << "  control_weight_per_a: " << values_yaml(spec.control_weight_per_a) << "\n";
  // One γ per file: channels that differ in weights each found their own by bisection, and the
  // registry takes one number, so only a common γ can be written.
  for (const config::HinfDiaChannel& c : channels) {
    if (c.result.gamma != channels[0].result.gamma) {
      throw std::domain_error(report.str() +
                              "the channels' bisections found different gammas: a hinf_dia file "
                              "takes one; give gamma as a number");
    }
  }
  yaml << "  gamma: " << number(channels[0].result.gamma) << "\n";
  if (spec.dia_weight_n) yaml << "  dia_weight_n: " << number(*spec.dia_weight_n) << "\n";
  yaml << "  discretise: " << spec.discretise << "\n";
  if (spec.current_loop_bandwidth_rad_s) {
    yaml << "  current_loop_bandwidth_rad_s: " << number(*spec.current_loop_bandwidth_rad_s)
         << "\n";
  }
  return YamlDesignResult{report.str(), yaml.str()};
}

}  // namespace maglev::design_tool
