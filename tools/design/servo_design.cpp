#include "tools/design/servo_design.h"

#include <algorithm>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "config/linear_controllers.h"
#include "core/design/observer_servo.h"
#include "core/design/servo.h"
#include "tools/design/report_format.h"

namespace maglev::design_tool {
namespace {

using Eigen::MatrixXd;
namespace des = core::design;

/// One channel's servo keys, read and checked against that channel's model (n states, one input,
/// one output) before anything is computed.
struct ChannelRequest {
  std::vector<std::complex<double>> poles;           ///< place: n + 1 poles of A_w + B_w·K_w
  MatrixXd Q, R;                                     ///< lqr: (n + 1)² over [x; w], 1×1
  std::vector<std::complex<double>> observer_poles;  ///< n poles of A − L·C
};

ChannelRequest read_channel(config::YamlMap& map, const std::string& method, Eigen::Index n) {
  ChannelRequest request;
  if (method == "place") {
    request.poles = parse_poles(map, "poles");
    if (static_cast<Eigen::Index>(request.poles.size()) != n + 1) {
      map.fail("poles", "need " + std::to_string(n + 1) + " poles (" + std::to_string(n) +
                            " plant states + 1 integrator), got " +
                            std::to_string(request.poles.size()));
    }
  } else {
    request.Q = config::parse_matrix(map, "Q");
    request.R = config::parse_matrix(map, "R");
    if (request.Q.rows() != n + 1 || request.Q.cols() != n + 1) {
      map.fail("Q", "must be " + std::to_string(n + 1) + "x" + std::to_string(n + 1) +
                        " (plant states then the integrator)");
    }
    if (request.R.rows() != 1 || request.R.cols() != 1) map.fail("R", "must be 1x1");
  }
  request.observer_poles = parse_poles(map, "observer_poles");
  if (static_cast<Eigen::Index>(request.observer_poles.size()) != n) {
    map.fail("observer_poles", "need " + std::to_string(n) + " poles (one per plant state), got " +
                                   std::to_string(request.observer_poles.size()));
  }
  return request;
}

/// Per rig channel, its request: the top-level keys for every channel, or `channels:` groups
/// that name every rig channel exactly once (`names: [...]` by the rig's channel names).
std::vector<ChannelRequest> read_channels(config::YamlMap& root, const config::RigConfig& rig,
                                          const std::string& method,
                                          const std::vector<core::LinearModel>& models) {
  const Eigen::Index n = models.front().A.rows();
  if (!root.has("channels")) {
    return std::vector<ChannelRequest>(models.size(), read_channel(root, method, n));
  }
  const YAML::Node groups = root.node("channels");
  if (!groups.IsSequence() || groups.size() == 0) {
    root.fail("channels", "expected a list of groups, each {names: [channel, ...], design keys}");
  }
  std::vector<std::optional<ChannelRequest>> out(models.size());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::string path = "channels[" + std::to_string(g) + "]";
    if (!groups[g].IsMap()) root.fail_at(groups[g], path, "expected a mapping");
    config::YamlMap group(groups[g], root.file(), path, groups[g].Mark().line + 1);
    const YAML::Node names = group.node("names");
    if (!names.IsSequence() || names.size() == 0) {
      group.fail("names", "expected a list of the rig's channel names");
    }
    const ChannelRequest request = read_channel(group, method, n);
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string at = group.key_path("names") + "[" + std::to_string(i) + "]";
      const std::string name = names[i].IsScalar() ? names[i].Scalar() : std::string();
      std::size_t c = 0;
      while (c < rig.channels.size() && rig.channels[c] != name) ++c;
      if (c == rig.channels.size()) {
        std::string known;
        for (const std::string& ch : rig.channels) known += (known.empty() ? "" : ", ") + ch;
        group.fail_at(names[i], at, "'" + name + "' is not a channel of the rig (" + known + ")");
      }
      if (out[c]) group.fail_at(names[i], at, "channel '" + name + "' is already designed");
      out[c] = request;
    }
    group.finish();
  }
  std::vector<ChannelRequest> requests;
  for (std::size_t c = 0; c < out.size(); ++c) {
    if (!out[c]) root.fail("channels", "no design for the rig's channel '" + rig.channels[c] + "'");
    requests.push_back(*out[c]);
  }
  return requests;
}

struct ChannelDesign {
  des::ServoGain gain;
  des::ObserverServoDesign design;
};

std::string method_line(const std::string& method, const des::ServoGain& gain) {
  return method == "place" ? "pole placement (KNV) on the integrator-augmented model"
                           : "LQR (CARE residual " + short_number(gain.care_residual) + ")";
}

std::string channel_text(const config::RigConfig& rig, const std::string& method,
                         const std::vector<std::size_t>& same, const ChannelDesign& c) {
  const des::ObserverServoDesign& d = c.design;
  std::ostringstream out;
  std::string names;
  for (std::size_t k : same) names += (names.empty() ? "" : ", ") + rig.channels[k];
  out << "--- channel " << names << ": " << method_line(method, c.gain) << "\n"
      << text_matrix("K_w (u = K_w [x; w], x the channel model's state, w the integral of r - y)",
                     c.gain.K_w())
      << text_matrix("L (observer)", d.L)
      << text_poles("design poles (A_w + B_w K_w)", c.gain.closed_loop_poles)
      << text_poles("observer poles (A - L C)", d.observer_poles)
      << text_poles("sampled loop on the channel model with delay, as s = ln(z)/Ts",
                    d.sampled_loop_poles)
      << "sampled loop spectral radius: " << short_number(d.sampled_loop_spectral_radius)
      << (d.sampled_loop_spectral_radius < 1.0 ? " (stable)\n" : " (UNSTABLE)\n")
      << text_matrix("Ad", d.law.Ad) << text_matrix("Bd", d.law.Bd) << text_matrix("Cd", d.law.Cd)
      << text_matrix("Dd", d.law.Dd) << "on the channel model:\n"
      << margins_text(d.margins);
  return out.str();
}

}  // namespace

YamlDesignResult design_servo(const config::RigConfig& rig, config::YamlMap& root,
                              const DesignHeader& header, const std::filesystem::path& design_file,
                              const std::filesystem::path& out_file) {
  const std::string discretise = root.text("discretise");
  if (discretise != "zoh" && discretise != "tustin") {
    root.fail("discretise", "expected zoh or tustin, got '" + discretise + "'");
  }
  const std::vector<core::LinearModel> models = config::channel_models_of_rig(rig);
  const std::vector<ChannelRequest> requests = read_channels(root, rig, header.method, models);
  root.finish();

  std::vector<ChannelDesign> designs;
  for (std::size_t c = 0; c < models.size(); ++c) {
    const ChannelRequest& r = requests[c];
    des::ServoGain gain = header.method == "place" ? des::place_servo(models[c], r.poles)
                                                   : des::lqr_servo(models[c], r.Q, r.R);
    des::ObserverServoDesign design = des::design_observer_servo(
        models[c], gain, r.observer_poles, rig.sample_period_s,
        discretise == "zoh" ? des::Discretisation::zoh : des::Discretisation::tustin);
    designs.push_back(ChannelDesign{std::move(gain), std::move(design)});
  }

  // Block-diagonal law: channel c's law reads gap c and drives command c.
  Eigen::Index n = 0;
  for (const ChannelDesign& d : designs) n += d.design.law.Ad.rows();
  const auto channels = static_cast<Eigen::Index>(designs.size());
  MatrixXd ad = MatrixXd::Zero(n, n), bd = MatrixXd::Zero(n, channels),
           cd = MatrixXd::Zero(channels, n), dd = MatrixXd::Zero(channels, channels);
  Eigen::Index at = 0;
  for (Eigen::Index c = 0; c < channels; ++c) {
    const des::DiscreteStateSpace& law = designs[static_cast<std::size_t>(c)].design.law;
    const Eigen::Index nk = law.Ad.rows();
    ad.block(at, at, nk, nk) = law.Ad;
    bd.block(at, c, nk, 1) = law.Bd;
    cd.block(c, at, 1, nk) = law.Cd;
    dd(c, c) = law.Dd(0, 0);
    at += nk;
  }
  const des::DiscreteStateSpace law(ad, bd, cd, dd, rig.sample_period_s);
  const CoupledLoop coupled = analyse_coupled_loop(config::linearize_rig(rig), law);

  std::ostringstream report;
  report << "maglev-design: " << header.id << " on " << rig.path.string() << " (" << rig.model
         << ", " << channels << " channel" << (channels == 1 ? "" : "s")
         << ", Ts = " << short_number(rig.sample_period_s) << " s)\n"
         << "method: " << header.method << " observer servo per channel on its SISO model, "
         << discretise << " at Ts\n";
  std::vector<bool> reported(designs.size(), false);
  bool channel_unstable = false;
  for (std::size_t c = 0; c < designs.size(); ++c) {
    if (reported[c]) continue;
    std::vector<std::size_t> same;  // channels whose law is identical: one report
    for (std::size_t k = c; k < designs.size(); ++k) {
      if (!reported[k] && designs[k].design.law.Ad == designs[c].design.law.Ad &&
          designs[k].design.law.Bd == designs[c].design.law.Bd &&
          designs[k].design.law.Cd == designs[c].design.law.Cd &&
          designs[k].design.law.Dd == designs[c].design.law.Dd) {
        same.push_back(k);
        reported[k] = true;
      }
    }
    report << channel_text(rig, header.method, same, designs[c]);
    channel_unstable |= !(designs[c].design.sampled_loop_spectral_radius < 1.0);
  }
  report << "--- all channels together\n" << coupled_loop_text(rig, coupled);
  if (channel_unstable) {
    throw std::domain_error(report.str() +
                            "a channel's sampled loop is unstable: choose slower poles or a "
                            "faster Ts");
  }
  require_stable(report.str(), coupled);

  double worst_s = 0.0;
  for (const des::StabilityMargins& m : coupled.margins) {
    worst_s = std::max(worst_s, m.peak_sensitivity);
  }
  std::ostringstream yaml;
  yaml << "# Written by maglev-design from " << design_file.filename().string() << ": "
       << method_line(header.method, designs.front().gain) << ",\n# observer-based servo per "
       << "channel on the " << rig.model << " rig's channel models, " << discretise
       << " at Ts, block-diagonal.\n# Regenerate rather than edit. Coupled sampled loop: spectral "
       << "radius " << short_number(coupled.spectral_radius_of_the_rest) << ", worst |S|max "
       << short_number(worst_s) << " (zone " << des::to_string(des::iso14839_zone(worst_s))
       << ").\n\n"
       << "id: " << header.id << "\n"
       << "type: state_space\n"
       << "description: "
       << (header.description ? *header.description : "maglev-design " + header.method + " servo")
       << "\n"
       << "rig: " << rig_reference(rig, out_file).generic_string() << "\n"
       << "sample_period_s: " << number(rig.sample_period_s) << "\n\n"
       << "limits:\n"
       << "  voltage_min_v: " << number(rig.limits.voltage_min_v) << "\n"
       << "  voltage_max_v: " << number(rig.limits.voltage_max_v) << "\n\n"
       << "design:\n"
       << "  Ad: " << yaml_matrix(ad) << "\n"
       << "  Bd: " << yaml_matrix(bd) << "\n"
       << "  Cd: " << yaml_matrix(cd) << "\n"
       << "  Dd: " << yaml_matrix(dd) << "\n"
       << "  bias: equilibrium\n";
  return YamlDesignResult{report.str(), yaml.str()};
}

}  // namespace maglev::design_tool
