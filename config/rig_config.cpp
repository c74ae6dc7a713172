#include "config/rig_config.h"

#include <algorithm>
#include <cctype>
#include <limits>
#include <stdexcept>

#include "config/ball_plant_type.h"
#include "config/yaml_map.h"

namespace maglev::config {
namespace {

std::string known_models() {
  std::string names;
  for (const PlantType& type : plant_types())
    names += (names.empty() ? "" : ", ") + std::string(type.name);
  return names;
}

core::CoilDriveParameters parse_actuator(YamlMap actuator) {
  core::CoilDriveParameters d;
  const std::string kind = actuator.text("kind");
  if (kind == "voltage") {
    d.kind = core::DriveKind::kVoltage;
  } else if (kind == "current_amplifier") {
    d.kind = core::DriveKind::kCurrentAmplifier;
    d.transconductance_a_per_v = actuator.positive_number("transconductance_a_per_v");
    d.bandwidth_rad_s = actuator.positive_number("bandwidth_rad_s");
    d.current_limit_a = actuator.positive_number("current_limit_a");
    d.supply_voltage_v = actuator.positive_number("supply_voltage_v");
  } else {
    actuator.fail("kind", "must be voltage or current_amplifier, got '" + kind + "'");
  }
  actuator.finish();
  return d;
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
  g.landing_overshoot_m = guard.positive_number("landing_overshoot_m");
  g.landed_confirm_ticks = static_cast<int>(guard.integer("landed_confirm_ticks", 1, 1000000));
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
  rig.plant_type = find_plant_type(rig.model);
  if (rig.plant_type == nullptr) {
    identity.fail("model", "unknown model '" + rig.model + "' (known: " + known_models() + ")");
  }
  identity.finish();

  rig.sample_period_s = root.positive_number("sample_period_s");
  if (rig.sample_period_s > 1.0) {
    root.fail("sample_period_s",
              "must be <= 1 s (it is the plant tick), got " + format_number(rig.sample_period_s));
  }
  {
    YamlMap block = root.map(rig.model);
    rig.plant = rig.plant_type->parse(block);
    block.finish();
  }
  rig.travel = rig.plant_type->travel(*rig.plant);
  if (rig.model == "ball") rig.ball = rig.plant_as<BallPlantParameters>("ball").ball;
  if (root.has("actuator")) rig.actuator = parse_actuator(root.map("actuator"));
  rig.limits = parse_limits(root.map("limits"));
  double travel_m = std::numeric_limits<double>::infinity();
  for (const ChannelTravel& t : rig.travel)
    travel_m = std::min(travel_m, t.support_gap_m - t.operating_gap_m);
  rig.guard = parse_guard(root.map("guard"), file, travel_m);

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
  const std::size_t expected = rig.travel.size();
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
  return rig.plant_type->build(*rig.plant, rig.actuator);
}

core::LinearModel linearize_rig(const RigConfig& rig) {
  return rig.plant_type->linearize(*rig.plant, rig.actuator);
}

std::vector<core::LinearModel> channel_models_of_rig(const RigConfig& rig) {
  return rig.plant_type->channel_models(*rig.plant, rig.actuator);
}

}  // namespace maglev::config
