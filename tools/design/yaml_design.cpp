#include "tools/design/yaml_design.h"

#include <cmath>
#include <complex>
#include <cstdio>
#include <iterator>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "config/linear_controllers.h"
#include "config/yaml_map.h"
#include "core/design/observer_servo.h"
#include "core/design/servo.h"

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

/// What a design file asks for, read and checked against the model's dimensions (n plant
/// states, one input, one output) before anything is computed.
struct DesignRequest {
  std::string id;
  std::string method;  ///< place | lqr
  std::optional<std::string> description;
  std::string discretise;                            ///< zoh | tustin
  std::vector<std::complex<double>> poles;           ///< place: n + 1 poles of A_w + B_w·K_w
  MatrixXd Q, R;                                     ///< lqr: (n + 1)² over [x; w], 1×1
  std::vector<std::complex<double>> observer_poles;  ///< n poles of A − L·C
};

void read_method(config::YamlMap& root, Eigen::Index n, DesignRequest& request) {
  const Eigen::Index p = 1, m = 1;
  if (request.method == "place") {
    request.poles = parse_poles(root, "poles");
    if (static_cast<Eigen::Index>(request.poles.size()) != n + p) {
      root.fail("poles", "need " + std::to_string(n + p) + " poles (" + std::to_string(n) +
                             " plant states + " + std::to_string(p) + " integrator), got " +
                             std::to_string(request.poles.size()));
    }
  } else if (request.method == "lqr") {
    request.Q = config::parse_matrix(root, "Q");
    request.R = config::parse_matrix(root, "R");
    if (request.Q.rows() != n + p || request.Q.cols() != n + p) {
      root.fail("Q", "must be " + std::to_string(n + p) + "x" + std::to_string(n + p) +
                         " (plant states then the integrator)");
    }
    if (request.R.rows() != m || request.R.cols() != m) {
      root.fail("R", "must be " + std::to_string(m) + "x" + std::to_string(m));
    }
  } else {
    root.fail("method", "expected place or lqr, got '" + request.method + "'");
  }
}

DesignRequest read_request(const std::filesystem::path& design_file,
                           const core::LinearModel& model) {
  const std::string file = design_file.string();
  config::YamlMap root(config::parse_yaml_text(config::read_text_file(design_file), file), file, "",
                       1);
  DesignRequest request;
  request.id = root.text("id");
  request.method = root.text("method");
  request.description = root.optional_text("description");
  request.discretise = root.text("discretise");
  if (request.discretise != "zoh" && request.discretise != "tustin") {
    root.fail("discretise", "expected zoh or tustin, got '" + request.discretise + "'");
  }
  const Eigen::Index n = model.A.rows(), m = model.B.cols(), p = model.C.rows();
  if (m != 1 || p != 1) {
    throw std::invalid_argument(
        "the servo design takes single-input single-output rigs (this "
        "one has " +
        std::to_string(m) + " inputs, " + std::to_string(p) + " outputs)");
  }
  read_method(root, n, request);
  request.observer_poles = parse_poles(root, "observer_poles");
  if (static_cast<Eigen::Index>(request.observer_poles.size()) != n) {
    root.fail("observer_poles", "need " + std::to_string(n) + " poles (one per plant state), got " +
                                    std::to_string(request.observer_poles.size()));
  }
  root.finish();
  return request;
}

std::string method_line(const DesignRequest& request, const core::design::ServoGain& gain) {
  return request.method == "place" ? "pole placement (KNV) on the integrator-augmented model"
                                   : "LQR (CARE residual " + short_number(gain.care_residual) + ")";
}

std::string margins_text(const core::design::StabilityMargins& margins) {
  return "gain margin: " + short_number(margins.gain_margin_db) + " dB" +
         (margins.phase_crossover_rad_s
              ? " at " + short_number(*margins.phase_crossover_rad_s) + " rad/s"
              : std::string()) +
         "\nphase margin: " + short_number(margins.phase_margin_deg) + " deg" +
         (margins.gain_crossover_rad_s
              ? " at " + short_number(*margins.gain_crossover_rad_s) + " rad/s"
              : std::string()) +
         "\n|S|max: " + short_number(margins.peak_sensitivity) + " at " +
         short_number(margins.peak_sensitivity_rad_s) + " rad/s, ISO 14839-3 zone " +
         core::design::to_string(margins.zone) + "\n";
}

std::string report_text(const config::RigConfig& rig, const DesignRequest& request,
                        const core::design::ObserverServoDesign& design) {
  const core::design::DiscreteStateSpace& law = design.law;
  const double radius = design.sampled_loop_spectral_radius;
  std::ostringstream report;
  report << "maglev-design: " << request.id << " on " << rig.path.string() << " (" << rig.model
         << ", Ts = " << short_number(rig.sample_period_s) << " s)\n"
         << "method: " << method_line(request, design.gain) << ", observer by pole placement, "
         << request.discretise << " at Ts\n"
         << text_matrix("K_w (u = K_w [x; w], x the model state, w the integral of r - y)",
                        design.gain.K_w())
         << text_matrix("L (observer)", design.L)
         << text_poles("design poles (A_w + B_w K_w)", design.gain.closed_loop_poles)
         << text_poles("observer poles (A - L C)", design.observer_poles)
         << text_poles("sampled loop with delay, as s = ln(z)/Ts", design.sampled_loop_poles)
         << "sampled loop spectral radius: " << short_number(radius)
         << (radius < 1.0 ? " (stable)\n" : " (UNSTABLE)\n") << text_matrix("Ad", law.Ad)
         << text_matrix("Bd", law.Bd) << text_matrix("Cd", law.Cd) << text_matrix("Dd", law.Dd)
         << margins_text(design.margins);
  return report.str();
}

/// The rig as the controller file names it: relative when both live in the same tree (a
/// repository's config/), so the pair can move together; absolute otherwise (a file written to
/// /tmp should not climb to the root).
std::filesystem::path rig_reference(const config::RigConfig& rig,
                                    const std::filesystem::path& out_file) {
  const std::filesystem::path out_dir =
      std::filesystem::absolute(out_file).parent_path().lexically_normal();
  const std::filesystem::path rig_abs = std::filesystem::absolute(rig.path).lexically_normal();
  const bool same_tree = std::distance(rig_abs.begin(), rig_abs.end()) > 1 &&
                         std::distance(out_dir.begin(), out_dir.end()) > 1 &&
                         *std::next(rig_abs.begin()) == *std::next(out_dir.begin());
  return same_tree ? rig_abs.lexically_relative(out_dir) : rig_abs;
}

std::string controller_yaml(const config::RigConfig& rig, const std::filesystem::path& design_file,
                            const std::filesystem::path& out_file, const DesignRequest& request,
                            const core::design::ObserverServoDesign& design) {
  const core::design::StabilityMargins& margins = design.margins;
  std::ostringstream yaml;
  yaml << "# Written by maglev-design from " << design_file.filename().string() << ": "
       << method_line(request, design.gain) << ",\n# observer-based servo on the " << rig.model
       << " rig's linearisation, " << request.discretise << " at Ts. Regenerate rather than edit.\n"
       << "# |S|max " << short_number(margins.peak_sensitivity) << " (zone "
       << core::design::to_string(margins.zone) << "), GM " << short_number(margins.gain_margin_db)
       << " dB, PM " << short_number(margins.phase_margin_deg) << " deg.\n\n"
       << "id: " << request.id << "\n"
       << "type: state_space\n"
       << "description: "
       << (request.description ? *request.description
                               : "maglev-design " + request.method + " servo")
       << "\n"
       << "rig: " << rig_reference(rig, out_file).generic_string() << "\n"
       << "sample_period_s: " << number(rig.sample_period_s) << "\n\n"
       << "limits:\n"
       << "  voltage_min_v: " << number(rig.limits.voltage_min_v) << "\n"
       << "  voltage_max_v: " << number(rig.limits.voltage_max_v) << "\n\n"
       << "design:\n"
       << "  Ad: " << yaml_matrix(design.law.Ad) << "\n"
       << "  Bd: " << yaml_matrix(design.law.Bd) << "\n"
       << "  Cd: " << yaml_matrix(design.law.Cd) << "\n"
       << "  Dd: " << yaml_matrix(design.law.Dd) << "\n"
       << "  bias: equilibrium\n";
  return yaml.str();
}

}  // namespace

YamlDesignResult design_from_yaml(const config::RigConfig& rig,
                                  const std::filesystem::path& design_file,
                                  const std::filesystem::path& out_file) {
  // The plant-type registry (config/plant_registry.h) linearises any model it knows, with the
  // actuator command as input and the gaps as output.
  const core::LinearModel model = config::linearize_rig(rig);
  const DesignRequest request = read_request(design_file, model);
  const core::design::ServoGain gain = request.method == "place"
                                           ? core::design::place_servo(model, request.poles)
                                           : core::design::lqr_servo(model, request.Q, request.R);
  const core::design::ObserverServoDesign design = core::design::design_observer_servo(
      model, gain, request.observer_poles, rig.sample_period_s,
      request.discretise == "zoh" ? core::design::Discretisation::zoh
                                  : core::design::Discretisation::tustin);
  const std::string report = report_text(rig, request, design);
  if (!(design.sampled_loop_spectral_radius < 1.0)) {
    throw std::domain_error(report +
                            "the sampled loop is unstable: choose slower poles or a faster Ts");
  }
  return YamlDesignResult{report, controller_yaml(rig, design_file, out_file, request, design)};
}

}  // namespace maglev::design_tool
