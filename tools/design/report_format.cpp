#include "tools/design/report_format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <stdexcept>

#include "core/design/c2d.h"

namespace maglev::design_tool {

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

CoupledLoop analyse_coupled_loop(const core::LinearModel& measured,
                                 const core::design::DiscreteStateSpace& law) {
  namespace des = core::design;
  const des::StateSpace plant(measured.A, measured.B, measured.C,
                              MatrixXd::Zero(measured.C.rows(), measured.B.cols()));
  const des::DiscreteStateSpace sampled = des::c2d_zoh(plant, law.Ts);
  CoupledLoop loop;
  loop.poles = des::sampled_loop_poles(sampled, law);
  for (const std::complex<double>& z : loop.poles.z) {
    if (std::abs(z - 1.0) <= kHeldIntegratorTolerance) {
      ++loop.held_integrator_modes;
    } else {
      loop.spectral_radius_of_the_rest = std::max(loop.spectral_radius_of_the_rest, std::abs(z));
    }
  }
  for (Eigen::Index c = 0; c < law.output_count(); ++c) {
    loop.margins.push_back(des::loop_at_a_time_margins(sampled, law, c));
  }
  return loop;
}

std::string coupled_loop_text(const config::RigConfig& rig, const CoupledLoop& loop) {
  const double radius = loop.spectral_radius_of_the_rest;
  // Ten digits: a pole at −0.004 rad/s is z = 1 − 4e-7, which six digits would print as 1.
  char radius_text[40];
  std::snprintf(radius_text, sizeof radius_text, "%.10g", radius);
  std::string out = text_poles("coupled sampled loop (full " + rig.model +
                                   " linearisation, the law, delay), " + "as s = ln(z)/Ts",
                               loop.poles.s) +
                    "coupled sampled loop spectral radius: " + std::string(radius_text) +
                    (radius < 1.0 ? " (stable)\n" : " (UNSTABLE)\n");
  if (loop.held_integrator_modes > 0) {
    out += "note: " + std::to_string(loop.held_integrator_modes) + " pole(s) at z = 1 (within " +
           short_number(kHeldIntegratorTolerance) +
           "): integrator combinations no gap sees (more integrators than the body has degrees "
           "of freedom). They hold a self-equilibrated current pattern that moves nothing: "
           "consistent references leave it at zero, inconsistent ones or sensor offsets wind it "
           "up until the coils saturate.\n";
  }
  for (std::size_t c = 0; c < loop.margins.size(); ++c) {
    const std::string name = c < rig.channels.size() ? rig.channels[c] : std::to_string(c);
    out += "channel " + name + ", loop broken at its command, the others closed:\n" +
           margins_text(loop.margins[c]);
  }
  return out;
}

void require_stable(const std::string& report, const CoupledLoop& loop) {
  if (loop.spectral_radius_of_the_rest < 1.0) return;
  Eigen::Index worst = -1;
  for (Eigen::Index i = 0; i < loop.poles.z.size(); ++i) {
    const std::complex<double> z = loop.poles.z[i];
    if (std::abs(z - 1.0) > kHeldIntegratorTolerance &&
        (worst < 0 || std::abs(z) > std::abs(loop.poles.z[worst]))) {
      worst = i;
    }
  }
  const std::complex<double> s = loop.poles.s[worst];
  throw std::domain_error(report + "the coupled sampled loop is unstable: spectral radius " +
                          short_number(loop.spectral_radius_of_the_rest) + ", pole " +
                          short_number(s.real()) + (s.imag() >= 0 ? "+" : "-") +
                          short_number(std::abs(s.imag())) +
                          "j rad/s: the channels' coupling defeats the decentralised design "
                          "(choose slower poles or other weights)");
}

}  // namespace maglev::design_tool
