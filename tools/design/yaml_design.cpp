#include "tools/design/yaml_design.h"

#include <cmath>
#include <complex>
#include <cstdio>
#include <iterator>
#include <numbers>
#include <sstream>
#include <vector>

#include "config/linear_controllers.h"
#include "config/yaml_map.h"
#include "core/design/c2d.h"
#include "core/design/care.h"
#include "core/design/lti.h"
#include "core/design/margins.h"
#include "core/design/place.h"

namespace maglev::design_tool {
namespace {

using Eigen::MatrixXd;

std::string number(double x) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

std::string short_number(double x) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

std::string yaml_matrix(const MatrixXd& m) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    out += i == 0 ? "[" : ", [";
    for (Eigen::Index j = 0; j < m.cols(); ++j) out += (j == 0 ? "" : ", ") + number(m(i, j));
    out += "]";
  }
  return out + "]";
}

std::string text_matrix(const std::string& name, const MatrixXd& m) {
  std::string out =
      name + " (" + std::to_string(m.rows()) + "x" + std::to_string(m.cols()) + "):\n";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    out += "   ";
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      char buffer[40];
      std::snprintf(buffer, sizeof buffer, " %14.6g", m(i, j));
      out += buffer;
    }
    out += "\n";
  }
  return out;
}

std::string text_poles(const std::string& name, const Eigen::VectorXcd& p) {
  std::string out = name + ":";
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    out += " " + short_number(p[i].real());
    if (p[i].imag() != 0.0) {
      out += (p[i].imag() > 0 ? "+" : "-") + short_number(std::abs(p[i].imag())) + "j";
    }
  }
  return out + "\n";
}

std::vector<std::complex<double>> parse_poles(config::YamlMap& design, std::string_view key) {
  const YAML::Node node = design.node(key);
  const std::string path = design.key_path(key);
  if (!node.IsSequence() || node.size() == 0) {
    design.fail(key, "expected a list of poles [rad/s]: numbers or [re, im] pairs");
  }
  std::vector<std::complex<double>> poles;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node p = node[i];
    const std::string item = path + "[" + std::to_string(i) + "]";
    try {
      if (p.IsScalar()) {
        poles.emplace_back(p.as<double>(), 0.0);
      } else if (p.IsSequence() && p.size() == 2) {
        poles.emplace_back(p[0].as<double>(), p[1].as<double>());
      } else {
        design.fail_at(p, item, "expected a number or an [re, im] pair");
      }
    } catch (const YAML::Exception&) {
      design.fail_at(p, item, "expected numbers");
    }
    if (!(poles.back().real() < 0.0)) {
      design.fail_at(p, item, "must have a negative real part (a stable closed loop)");
    }
  }
  return poles;
}

/// The rig's linearisation with the actuator command as input and the gaps as output, from the
/// plant-type registry (config/plant_registry.h), so any model the registry knows can be designed.
core::LinearModel rig_model(const config::RigConfig& rig) { return config::linearize_rig(rig); }

/// Discrete closed loop of the ZOH plant, the one-sample computational delay and the law:
/// states [plant x, controller x, delayed command]. Its eigenvalues are what the rig will show.
Eigen::VectorXcd sampled_loop_poles(const core::design::DiscreteStateSpace& plant,
                                    const core::design::DiscreteStateSpace& law) {
  const Eigen::Index n = plant.state_count(), nc = law.state_count(), m = plant.input_count();
  MatrixXd loop = MatrixXd::Zero(n + nc + m, n + nc + m);
  loop.block(0, 0, n, n) = plant.Ad;
  loop.block(0, n + nc, n, m) = plant.Bd;
  loop.block(n, 0, nc, n) = law.Bd * plant.Cd;
  loop.block(n, n, nc, nc) = law.Ad;
  loop.block(n + nc, 0, m, n) = law.Dd * plant.Cd;
  loop.block(n + nc, n, m, nc) = law.Cd;
  return loop.eigenvalues();
}

/// K(e^{jωTs}) of a SISO discrete law by a partial-pivot LU. design::frequency_response refuses
/// points whose pivot is small against the largest entry of zI − Ad, and the observer's gains
/// (volts per metre, amperes per metre) make that entry large, so near the integrator's z = 1 it
/// would call low frequencies poles; the loop is evaluated at ω ≥ 0.1 rad/s, away from z = 1.
std::complex<double> law_response(const core::design::DiscreteStateSpace& law, double w) {
  const std::complex<double> z = std::exp(std::complex<double>(0.0, w * law.Ts));
  Eigen::MatrixXcd shifted = -law.Ad.cast<std::complex<double>>();
  shifted.diagonal().array() += z;
  const Eigen::VectorXcd x =
      shifted.partialPivLu().solve(law.Bd.col(0).cast<std::complex<double>>());
  return (law.Cd.row(0).cast<std::complex<double>>() * x)(0) + law.Dd(0, 0);
}

}  // namespace

YamlDesignResult design_from_yaml(const config::RigConfig& rig,
                                  const std::filesystem::path& design_file,
                                  const std::filesystem::path& out_file) {
  const std::string file = design_file.string();
  config::YamlMap root(config::parse_yaml_text(config::read_text_file(design_file), file), file, "",
                       1);
  const std::string id = root.text("id");
  const std::string method = root.text("method");
  const auto description = root.optional_text("description");
  const std::string discretise = root.text("discretise");
  if (discretise != "zoh" && discretise != "tustin") {
    root.fail("discretise", "expected zoh or tustin, got '" + discretise + "'");
  }
  const core::LinearModel model = rig_model(rig);
  const Eigen::Index n = model.A.rows(), m = model.B.cols(), p = model.C.rows();
  if (m != 1 || p != 1) {
    throw std::invalid_argument(
        "the servo design takes single-input single-output rigs (this "
        "one has " +
        std::to_string(m) + " inputs, " + std::to_string(p) + " outputs)");
  }
  // Servo augmentation with w' = y − r: the integrator makes the static error zero.
  MatrixXd a_aug = MatrixXd::Zero(n + p, n + p);
  a_aug.topLeftCorner(n, n) = model.A;
  a_aug.bottomLeftCorner(p, n) = model.C;
  MatrixXd b_aug = MatrixXd::Zero(n + p, m);
  b_aug.topRows(n) = model.B;

  std::ostringstream report;
  MatrixXd k;  // u = −K·[x; w]
  std::string method_line;
  if (method == "place") {
    const auto poles = parse_poles(root, "poles");
    if (static_cast<Eigen::Index>(poles.size()) != n + p) {
      root.fail("poles", "need " + std::to_string(n + p) + " poles (" + std::to_string(n) +
                             " plant states + " + std::to_string(p) + " integrator), got " +
                             std::to_string(poles.size()));
    }
    k = core::design::place(a_aug, b_aug, poles).K;
    method_line = "pole placement (KNV) on the integrator-augmented model";
  } else if (method == "lqr") {
    const MatrixXd q = config::parse_matrix(root, "Q");
    const MatrixXd r = config::parse_matrix(root, "R");
    if (q.rows() != n + p || q.cols() != n + p) {
      root.fail("Q", "must be " + std::to_string(n + p) + "x" + std::to_string(n + p) +
                         " (plant states then the integrator)");
    }
    if (r.rows() != m || r.cols() != m) {
      root.fail("R", "must be " + std::to_string(m) + "x" + std::to_string(m));
    }
    const core::design::CareSolution care = core::design::solve_care(a_aug, b_aug, q, r);
    k = care.K;
    method_line = "LQR (CARE residual " + short_number(care.residual) + ")";
  } else {
    root.fail("method", "expected place or lqr, got '" + method + "'");
  }
  const auto observer_poles = parse_poles(root, "observer_poles");
  if (static_cast<Eigen::Index>(observer_poles.size()) != n) {
    root.fail("observer_poles", "need " + std::to_string(n) + " poles (one per plant state), got " +
                                    std::to_string(observer_poles.size()));
  }
  root.finish();
  // Observer gain by duality: eig(A − L·C) = eig(Aᵀ − Cᵀ·Lᵀ).
  const MatrixXd l =
      core::design::place(model.A.transpose(), model.C.transpose(), observer_poles).K.transpose();
  const MatrixXd kx = k.leftCols(n), kw = k.rightCols(p);

  // Controller on y' = y − r, states [x̂; w]: x̂' = A x̂ + B u + L (y' − C x̂), w' = y',
  // u = −Kx x̂ − Kw w.
  MatrixXd ac = MatrixXd::Zero(n + p, n + p);
  ac.topLeftCorner(n, n) = model.A - model.B * kx - l * model.C;
  ac.topRightCorner(n, p) = -model.B * kw;
  MatrixXd bc(n + p, p);
  bc.topRows(n) = l;
  bc.bottomRows(p).setIdentity();
  MatrixXd cc(m, n + p);
  cc << -kx, -kw;
  const core::design::StateSpace law(ac, bc, cc, MatrixXd::Zero(m, p));
  const double ts = rig.sample_period_s;
  const core::design::DiscreteStateSpace dlaw =
      discretise == "zoh" ? core::design::c2d_zoh(law, ts) : core::design::c2d_tustin(law, ts);
  const core::design::StateSpace plant(model);
  const core::design::DiscreteStateSpace dplant = core::design::c2d_zoh(plant, ts);

  // Loop for the margins (negative-feedback convention L = −P·K): continuous plant, the
  // discrete law, the one-sample delay and the zero-order hold.
  const core::design::LoopResponse loop = [&](double w) {
    const std::complex<double> jwt(0.0, w * ts);
    const std::complex<double> hold = (1.0 - std::exp(-jwt)) / jwt;
    return -core::design::frequency_response(plant, w)(0, 0) * law_response(dlaw, w) *
           std::exp(-jwt) * hold;
  };
  core::design::MarginOptions grid;
  grid.omega_min_rad_s = 0.1;
  grid.omega_max_rad_s = 0.999 * std::numbers::pi / ts;
  const core::design::StabilityMargins margins = core::design::stability_margins(loop, grid);
  const Eigen::VectorXcd design_poles = (a_aug - b_aug * k).eigenvalues();
  const Eigen::VectorXcd observer = (model.A - l * model.C).eigenvalues();
  const Eigen::VectorXcd z = sampled_loop_poles(dplant, dlaw);
  Eigen::VectorXcd s_equivalent(z.size());
  double largest_z = 0.0;
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    s_equivalent[i] = std::log(z[i]) / ts;
    largest_z = std::max(largest_z, std::abs(z[i]));
  }

  report << "maglev-design: " << id << " on " << rig.path.string() << " (" << rig.model
         << ", Ts = " << short_number(ts) << " s)\n"
         << "method: " << method_line << ", observer by pole placement, " << discretise
         << " at Ts\n"
         << text_matrix("K (u = -K [x; w], x the model state, w the integral of y - r)", k)
         << text_matrix("L (observer)", l) << text_poles("design poles (A_w - B_w K)", design_poles)
         << text_poles("observer poles (A - L C)", observer)
         << text_poles("sampled loop with delay, as s = ln(z)/Ts", s_equivalent)
         << "sampled loop spectral radius: " << short_number(largest_z)
         << (largest_z < 1.0 ? " (stable)\n" : " (UNSTABLE)\n") << text_matrix("Ad", dlaw.Ad)
         << text_matrix("Bd", dlaw.Bd) << text_matrix("Cd", dlaw.Cd) << text_matrix("Dd", dlaw.Dd)
         << "gain margin: " << short_number(margins.gain_margin_db) << " dB"
         << (margins.phase_crossover_rad_s
                 ? " at " + short_number(*margins.phase_crossover_rad_s) + " rad/s"
                 : std::string())
         << "\nphase margin: " << short_number(margins.phase_margin_deg) << " deg"
         << (margins.gain_crossover_rad_s
                 ? " at " + short_number(*margins.gain_crossover_rad_s) + " rad/s"
                 : std::string())
         << "\n|S|max: " << short_number(margins.peak_sensitivity) << " at "
         << short_number(margins.peak_sensitivity_rad_s) << " rad/s, ISO 14839-3 zone "
         << core::design::to_string(margins.zone) << "\n";
  if (largest_z >= 1.0) {
    throw std::domain_error(report.str() +
                            "the sampled loop is unstable: choose slower poles or a faster Ts");
  }

  const std::filesystem::path out_dir =
      std::filesystem::absolute(out_file).parent_path().lexically_normal();
  // Relative when both live in the same tree (a repository's config/), so the pair can move
  // together; absolute otherwise (a file written to /tmp should not climb to the root).
  const std::filesystem::path rig_abs = std::filesystem::absolute(rig.path).lexically_normal();
  const bool same_tree = std::distance(rig_abs.begin(), rig_abs.end()) > 1 &&
                         std::distance(out_dir.begin(), out_dir.end()) > 1 &&
                         *std::next(rig_abs.begin()) == *std::next(out_dir.begin());
  const std::filesystem::path rig_rel = same_tree ? rig_abs.lexically_relative(out_dir) : rig_abs;
  std::ostringstream yaml;
  yaml << "# Written by maglev-design from " << design_file.filename().string() << ": "
       << method_line << ",\n# observer-based servo on the " << rig.model
       << " rig's linearisation, " << discretise << " at Ts. Regenerate rather than edit.\n"
       << "# |S|max " << short_number(margins.peak_sensitivity) << " (zone "
       << core::design::to_string(margins.zone) << "), GM " << short_number(margins.gain_margin_db)
       << " dB, PM " << short_number(margins.phase_margin_deg) << " deg.\n\n"
       << "id: " << id << "\n"
       << "type: state_space\n"
       << "description: " << (description ? *description : "maglev-design " + method + " servo")
       << "\n"
       << "rig: " << rig_rel.generic_string() << "\n"
       << "sample_period_s: " << number(ts) << "\n\n"
       << "limits:\n"
       << "  voltage_min_v: " << number(rig.limits.voltage_min_v) << "\n"
       << "  voltage_max_v: " << number(rig.limits.voltage_max_v) << "\n\n"
       << "design:\n"
       << "  Ad: " << yaml_matrix(dlaw.Ad) << "\n"
       << "  Bd: " << yaml_matrix(dlaw.Bd) << "\n"
       << "  Cd: " << yaml_matrix(dlaw.Cd) << "\n"
       << "  Dd: " << yaml_matrix(dlaw.Dd) << "\n"
       << "  bias: equilibrium\n";
  return YamlDesignResult{report.str(), yaml.str()};
}

}  // namespace maglev::design_tool
