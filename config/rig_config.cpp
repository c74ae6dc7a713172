#include "config/rig_config.h"

#include <cctype>
#include <stdexcept>

#include "config/yaml_map.h"

namespace maglev::config {
namespace {

/// Number of channels each model drives; the `channels` list must name exactly these.
int model_channel_count(const std::string& model) { return model == "ball" ? 1 : 0; }

core::BallParameters parse_ball(YamlMap ball) {
  core::BallParameters p;
  p.mass_kg = ball.positive_number("mass_kg");
  p.coil_turns = ball.positive_number("coil_turns");
  p.core_area_m2 = ball.positive_number("core_area_m2");
  p.magnetic_path_m = ball.positive_number("magnetic_path_m");
  p.relative_permeability = ball.positive_number("relative_permeability");
  if (p.relative_permeability < 1.0) {
    ball.fail("relative_permeability",
              "must be >= 1 (iron core), got " + format_number(p.relative_permeability));
  }
  p.coil_resistance_ohm = ball.positive_number("coil_resistance_ohm");
  if (auto inductance = ball.optional_number("inductance_h")) {
    if (*inductance <= 0.0) {
      ball.fail("inductance_h", "must be > 0 when given, got " + format_number(*inductance));
    }
    p.inductance_override_h = *inductance;
  }
  p.gravity_m_s2 = ball.positive_number("gravity_m_s2");
  p.operating_gap_m = ball.positive_number("operating_gap_m");
  p.support_gap_m = ball.positive_number("support_gap_m");
  p.magnet_face_gap_m = ball.positive_number("magnet_face_gap_m", true);
  if (p.support_gap_m <= p.operating_gap_m) {
    ball.fail("support_gap_m", "must be > operating_gap_m (" + format_number(p.operating_gap_m) +
                                   "), got " + format_number(p.support_gap_m));
  }
  if (p.magnet_face_gap_m >= p.operating_gap_m) {
    ball.fail("magnet_face_gap_m", "must be < operating_gap_m (" +
                                       format_number(p.operating_gap_m) + "), got " +
                                       format_number(p.magnet_face_gap_m));
  }
  p.rk4_substeps = static_cast<int>(ball.integer("rk4_substeps", 1, 1000));
  ball.finish();
  try {
    p.validate();  // core's own checks, in case they are stricter than the ones above
  } catch (const std::invalid_argument& e) {
    ball.fail("", e.what());
  }
  return p;
}

RigLimits parse_limits(YamlMap limits) {
  RigLimits l;
  l.voltage_min_v = limits.number("voltage_min_v");
  l.voltage_max_v = limits.number("voltage_max_v");
  if (l.voltage_min_v > 0.0) {
    limits.fail("voltage_min_v",
                "must be <= 0 (OFF and ESTOP apply 0 V), got " + format_number(l.voltage_min_v));
  }
  if (l.voltage_max_v <= l.voltage_min_v) {
    limits.fail("voltage_max_v", "must be > voltage_min_v (" + format_number(l.voltage_min_v) +
                                     "), got " + format_number(l.voltage_max_v));
  }
  if (l.voltage_max_v <= 0.0) {
    limits.fail("voltage_max_v", "must be > 0 (the coil must be able to lift), got " +
                                     format_number(l.voltage_max_v));
  }
  l.current_max_a = limits.positive_number("current_max_a");
  limits.finish();
  return l;
}

/// `travel_m`: support gap minus operating gap, the distance a landing covers.
GuardConfig parse_guard(YamlMap guard, const std::filesystem::path& rig_file, double travel_m) {
  GuardConfig g;
  g.hold_ticks = static_cast<int>(guard.integer("hold_ticks", 1, 1000000));
  g.supervisor_timeout_s = guard.positive_number("supervisor_timeout_s");
  g.lockstep_timeout_s = guard.positive_number("lockstep_timeout_s");
  g.landing_rate_m_s = guard.positive_number("landing_rate_m_s");
  g.landed_tolerance_m = guard.positive_number("landed_tolerance_m");
  if (g.landed_tolerance_m >= travel_m) {
    guard.fail("landed_tolerance_m", "must be < support_gap_m - operating_gap_m (" +
                                         format_number(travel_m) +
                                         "), or levitation would count as landed");
  }
  const std::filesystem::path fallback(guard.text("fallback_controller"));
  g.fallback_controller = fallback.is_absolute() ? fallback : rig_file.parent_path() / fallback;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(g.fallback_controller, ec)) {
    guard.fail("fallback_controller", "no such file: " + g.fallback_controller.string() +
                                          " (paths are relative to the rig file)");
  }
  guard.finish();
  return g;
}

}  // namespace

RigConfig parse_rig(const std::string& yaml_text, const std::filesystem::path& file) {
  const std::string file_name = file.string();
  YamlMap root(parse_yaml_text(yaml_text, file_name), file_name, "", 1);
  RigConfig rig;
  rig.path = file;
  rig.yaml_text = yaml_text;

  YamlMap identity = root.map("rig");
  rig.name = identity.text("name");
  if (rig.name.size() > kMaxRigNameLength) {
    identity.fail("name", "longer than " + std::to_string(kMaxRigNameLength) + " characters");
  }
  for (char c : rig.name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) {
      identity.fail("name",
                    "may contain only letters, digits, '_', '-' and '.' (it names a DDS "
                    "partition), got '" +
                        rig.name + "'");
    }
  }
  rig.model = identity.text("model");
  if (model_channel_count(rig.model) == 0) {
    identity.fail("model", "unknown model '" + rig.model + "' (known: ball)");
  }
  identity.finish();

  rig.sample_period_s = root.positive_number("sample_period_s");
  if (rig.sample_period_s > 1.0) {
    root.fail("sample_period_s",
              "must be <= 1 s (it is the plant tick), got " + format_number(rig.sample_period_s));
  }
  if (rig.model == "ball") rig.ball = parse_ball(root.map("ball"));
  rig.limits = parse_limits(root.map("limits"));
  rig.guard =
      parse_guard(root.map("guard"), file, rig.ball.support_gap_m - rig.ball.operating_gap_m);

  YamlMap reference = root.map("reference");
  rig.reference_rate_m_s = reference.positive_number("rate_m_s", true);
  reference.finish();

  const YAML::Node channels = root.node("channels");
  if (!channels.IsSequence()) root.fail("channels", "expected a list of channel names");
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const std::string path = "channels[" + std::to_string(i) + "]";
    const YAML::Node channel = channels[i];
    if (!channel.IsScalar() || channel.Scalar().empty()) {
      root.fail_at(channel, path, "expected a channel name");
    }
    if (channel.Scalar().size() > kMaxChannelNameLength) {
      root.fail_at(channel, path,
                   "longer than " + std::to_string(kMaxChannelNameLength) + " characters");
    }
    for (const std::string& earlier : rig.channels) {
      if (earlier == channel.Scalar()) root.fail_at(channel, path, "duplicate channel name");
    }
    rig.channels.push_back(channel.Scalar());
  }
  const auto expected = static_cast<std::size_t>(model_channel_count(rig.model));
  if (rig.channels.size() != expected) {
    root.fail("channels", "model '" + rig.model + "' has " + std::to_string(expected) +
                              " channel(s), the list names " + std::to_string(rig.channels.size()));
  }
  root.finish();
  return rig;
}

RigConfig load_rig(const std::filesystem::path& path) {
  return parse_rig(read_text_file(path), path);
}

std::unique_ptr<core::PlantModel> make_plant(const RigConfig& rig) {
  if (rig.model == "ball") return std::make_unique<core::BallPlant>(rig.ball);
  throw ConfigError(rig.path.string(), 0, "rig.model",
                    "no simulator for model '" + rig.model + "'");
}

}  // namespace maglev::config
