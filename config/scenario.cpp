#include "config/scenario.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "config/yaml_map.h"

namespace maglev::config {
namespace {

/// A required two-element list of numbers [a, b] with b > a (a range or a band).
std::pair<double, double> number_pair(YamlMap& map, std::string_view key, const char* what) {
  const YAML::Node node = map.node(key);
  if (!node.IsSequence() || node.size() != 2) {
    map.fail(key, std::string("expected a list of two numbers [") + what + "]");
  }
  double values[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string path = map.key_path(key) + "[" + std::to_string(i) + "]";
    if (!node[i].IsScalar()) map.fail_at(node[i], path, "expected a number");
    try {
      values[i] = node[i].as<double>();
    } catch (const YAML::Exception&) {
      map.fail_at(node[i], path, "expected a number, got '" + node[i].Scalar() + "'");
    }
    if (!std::isfinite(values[i])) map.fail_at(node[i], path, "must be finite");
  }
  if (!(values[1] > values[0])) {
    map.fail(key, std::string("the second value must be > the first [") + what + "], got [" +
                      format_number(values[0]) + ", " + format_number(values[1]) + "]");
  }
  return {values[0], values[1]};
}

int channel_index(YamlMap& map, std::string_view key, int channel_count) {
  return static_cast<int>(map.integer(key, 0, channel_count - 1));
}

double optional_time(YamlMap& map, std::string_view key, double fallback) {
  const auto value = map.optional_number(key);
  return value ? *value : fallback;
}

core::DisturbanceSpec parse_step(YamlMap& d, int channels) {
  core::StepForce s;
  s.channel = channel_index(d, "channel", channels);
  s.amplitude_n = d.number("amplitude_n");
  s.at_s = d.number("at_s");
  s.until_s = optional_time(d, "until_s", s.until_s);
  if (s.until_s <= s.at_s) d.fail("until_s", "must be > at_s (" + format_number(s.at_s) + ")");
  return s;
}

core::DisturbanceSpec parse_sine(YamlMap& d, int channels, double sample_rate_hz) {
  core::SineForce s;
  s.channel = channel_index(d, "channel", channels);
  s.amplitude_n = d.number("amplitude_n");
  s.frequency_hz = d.positive_number("frequency_hz", true);
  if (s.frequency_hz >= 0.5 * sample_rate_hz) {
    d.fail("frequency_hz", "must be below the rig's Nyquist frequency (" +
                               format_number(0.5 * sample_rate_hz) + " Hz)");
  }
  s.phase_rad = d.number("phase_rad");
  s.start_s = optional_time(d, "start_s", s.start_s);
  s.stop_s = optional_time(d, "stop_s", s.stop_s);
  if (s.stop_s <= s.start_s)
    d.fail("stop_s", "must be > start_s (" + format_number(s.start_s) + ")");
  return s;
}

core::DisturbanceSpec parse_unbalance(YamlMap& d, int channels) {
  core::RotatingUnbalance u;
  const YAML::Node pair = d.node("channels");
  if (!pair.IsSequence() || pair.size() != 2) {
    d.fail("channels", "expected two channel indices [x, y]");
  }
  int index[2] = {0, 0};
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string path = d.key_path("channels") + "[" + std::to_string(i) + "]";
    try {
      index[i] = pair[i].as<int>();
    } catch (const YAML::Exception&) {
      d.fail_at(pair[i], path, "expected a channel index");
    }
    if (index[i] < 0 || index[i] >= channels) {
      d.fail_at(pair[i], path,
                "must be in [0, " + std::to_string(channels - 1) + "] (the rig has " +
                    std::to_string(channels) + " channel(s)), got " + std::to_string(index[i]));
    }
  }
  if (index[0] == index[1]) d.fail("channels", "x and y must be different channels");
  u.channel_x = index[0];
  u.channel_y = index[1];
  u.mass_eccentricity_kg_m = d.positive_number("mass_eccentricity_kg_m", true);
  u.speed_rad_s = d.number("speed_rad_s");
  u.phase_rad = d.number("phase_rad");
  u.start_s = optional_time(d, "start_s", u.start_s);
  return u;
}

core::DisturbanceSpec parse_noise(YamlMap& d, int channels, double sample_rate_hz) {
  core::BandLimitedNoise n;
  n.channel = channel_index(d, "channel", channels);
  const bool by_rms = d.has("rms_n");
  const bool by_psd = d.has("psd_n2_per_hz");
  if (by_rms == by_psd) {
    d.fail(by_rms ? "psd_n2_per_hz" : "rms_n",
           "give exactly one of rms_n (output RMS) and psd_n2_per_hz (in-band one-sided PSD)");
  }
  if (by_rms) n.rms_n = d.positive_number("rms_n");
  if (by_psd) n.psd_n2_per_hz = d.positive_number("psd_n2_per_hz");
  const auto [low_hz, high_hz] = number_pair(d, "band_hz", "low, high");
  if (low_hz < 0.0) d.fail("band_hz", "the low edge must be >= 0 Hz (0: a low-pass)");
  if (high_hz >= 0.45 * sample_rate_hz) {
    d.fail("band_hz", "the high edge must be below 0.45 x the rig's sample rate (" +
                          format_number(0.45 * sample_rate_hz) + " Hz)");
  }
  n.low_hz = low_hz;
  n.high_hz = high_hz;
  if (d.has("filter_order")) n.filter_order = static_cast<int>(d.integer("filter_order", 1, 8));
  n.seed =
      static_cast<std::uint64_t>(d.integer("seed", 0, std::numeric_limits<std::int64_t>::max()));
  n.start_s = optional_time(d, "start_s", n.start_s);
  n.stop_s = optional_time(d, "stop_s", n.stop_s);
  if (n.stop_s <= n.start_s)
    d.fail("stop_s", "must be > start_s (" + format_number(n.start_s) + ")");
  return n;
}

/// gap or current: `unit` is "m" or "a" (the key suffix).
core::MeasurementModel parse_measurement(YamlMap m, const std::string& unit) {
  core::MeasurementModel model;
  const std::string noise_key = "noise_" + unit, offset_key = "offset_" + unit;
  const std::string range_key = "full_scale_" + unit;
  if (auto noise = m.optional_number(noise_key)) {
    if (*noise < 0.0) m.fail(noise_key, "must be >= 0 (a standard deviation)");
    model.noise_sigma = *noise;
  }
  if (auto offset = m.optional_number(offset_key)) model.offset = *offset;
  const bool has_bits = m.has("adc_bits");
  const bool has_range = m.has(range_key);
  if (has_bits != has_range) {
    m.fail(has_bits ? "adc_bits" : range_key,  // at the one that is there
           "adc_bits and " + range_key + " go together (an ADC needs both)");
  }
  if (has_bits) {
    model.adc.bits = static_cast<int>(m.integer("adc_bits", 1, 32));
    const auto [min, max] = number_pair(m, range_key, "min, max");
    model.adc.min = min;
    model.adc.max = max;
  }
  m.finish();
  return model;
}

/// A list of numbers (finite), at least one.
std::vector<double> number_list(YamlMap& map, std::string_view key) {
  const YAML::Node node = map.node(key);
  if (!node.IsSequence() || node.size() == 0) map.fail(key, "expected a list of numbers");
  std::vector<double> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string path = map.key_path(key) + "[" + std::to_string(i) + "]";
    if (!node[i].IsScalar()) map.fail_at(node[i], path, "expected a number");
    double value = 0.0;
    try {
      value = node[i].as<double>();
    } catch (const YAML::Exception&) {
      map.fail_at(node[i], path, "expected a number");
    }
    if (!std::isfinite(value)) map.fail_at(node[i], path, "must be finite");
    values.push_back(value);
  }
  return values;
}

core::MultisineInjection parse_injection(YamlMap d, int channels, double sample_period_s) {
  const std::string kind = d.text("kind");
  if (kind != "multisine") d.fail("kind", "unknown kind '" + kind + "' (known: multisine)");
  core::MultisineInjection m;
  m.channel = channel_index(d, "channel", channels);
  m.amplitude_v = d.positive_number("amplitude_v");
  m.period_s = d.positive_number("period_s");
  const double samples = m.period_s / sample_period_s;
  if (std::abs(samples - std::round(samples)) > 1e-9 * samples || std::round(samples) < 4.0) {
    d.fail("period_s", "must be a whole number (>= 4) of the rig's sample period (" +
                           format_number(sample_period_s) + " s), got " + format_number(samples) +
                           " samples");
  }
  const double nyquist_hz = 0.5 / sample_period_s;
  const bool by_band = d.has("band_hz"), by_list = d.has("frequencies_hz");
  if (by_band == by_list) {
    d.fail(by_band ? "frequencies_hz" : "band_hz",
           "give exactly one of band_hz ([low, high]) and frequencies_hz (a list)");
  }
  if (by_band) {
    const auto [low_hz, high_hz] = number_pair(d, "band_hz", "low, high");
    if (low_hz <= 0.0) d.fail("band_hz", "the low edge must be > 0 Hz (no DC line)");
    if (high_hz >= nyquist_hz) {
      d.fail("band_hz", "the high edge must be below the rig's Nyquist frequency (" +
                            format_number(nyquist_hz) + " Hz)");
    }
    int per_decade = 0;
    if (d.has("lines_per_decade")) {
      per_decade = static_cast<int>(d.integer("lines_per_decade", 1, 1000));
    }
    try {
      m.harmonics = core::harmonics_in_band(m.period_s, low_hz, high_hz, per_decade);
    } catch (const std::invalid_argument&) {
      d.fail("band_hz",
             "holds no harmonic of 1/period_s = " + format_number(1.0 / m.period_s) + " Hz");
    }
  } else {
    if (d.has("lines_per_decade")) d.fail("lines_per_decade", "goes with band_hz only");
    const std::vector<double> list = number_list(d, "frequencies_hz");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string key = "frequencies_hz[" + std::to_string(i) + "]";
      const double h = list[i] * m.period_s;
      const double nearest = std::max(1.0, std::round(h));
      if (std::abs(h - nearest) > 1e-6 * std::max(1.0, h)) {
        d.fail("frequencies_hz", key + " = " + format_number(list[i]) +
                                     " Hz is not a harmonic of 1/period_s; nearest " +
                                     format_number(nearest / m.period_s) + " Hz");
      }
      if (list[i] <= 0.0 || list[i] >= nyquist_hz) {
        d.fail("frequencies_hz", key + " must be in (0, " + format_number(nyquist_hz) + ") Hz");
      }
      const int line = static_cast<int>(nearest);
      if (!m.harmonics.empty() && line <= m.harmonics.back()) {
        d.fail("frequencies_hz", key + ": the list must be strictly ascending");
      }
      m.harmonics.push_back(line);
    }
  }
  m.start_s = optional_time(d, "start_s", m.start_s);
  m.stop_s = optional_time(d, "stop_s", m.stop_s);
  if (m.stop_s <= m.start_s) {
    d.fail("stop_s", "must be > start_s (" + format_number(m.start_s) + ")");
  }
  d.finish();
  try {  // core's own checks, in case they are stricter than the ones above
    core::Multisine(m, sample_period_s);
  } catch (const std::invalid_argument& e) {
    d.fail("", e.what());
  }
  return m;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::filesystem::path& file,
                        int channel_count, double sample_period_s) {
  if (channel_count < 1 || channel_count > core::kMaxChannels || !(sample_period_s > 0.0)) {
    throw std::invalid_argument("parse_scenario: the rig's channel count or sample period");
  }
  const std::string file_name = file.string();
  YamlMap root(parse_yaml_text(yaml_text, file_name), file_name, "", 1);
  Scenario scenario;
  scenario.path = file;
  scenario.yaml_text = yaml_text;
  scenario.channel_count = channel_count;
  scenario.sample_period_s = sample_period_s;
  const double sample_rate_hz = 1.0 / sample_period_s;

  YamlMap identity = root.map("scenario");
  scenario.name = identity.text("name");
  scenario.description = identity.optional_text("description").value_or("");
  identity.finish();

  const YAML::Node list = root.node("disturbances");
  if (!list.IsSequence()) {
    root.fail("disturbances", "expected a list of disturbance sources ([] for none)");
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = "disturbances[" + std::to_string(i) + "]";
    if (!list[i].IsMap()) root.fail_at(list[i], path, "expected a mapping with a kind");
    YamlMap d(list[i], file_name, path, line_of(list[i]));
    const std::string kind = d.text("kind");
    core::DisturbanceSpec spec;
    if (kind == "step") {
      spec = parse_step(d, channel_count);
    } else if (kind == "sine") {
      spec = parse_sine(d, channel_count, sample_rate_hz);
    } else if (kind == "unbalance") {
      spec = parse_unbalance(d, channel_count);
    } else if (kind == "white_noise") {
      spec = parse_noise(d, channel_count, sample_rate_hz);
    } else {
      d.fail("kind", "unknown kind '" + kind + "' (known: step, sine, unbalance, white_noise)");
    }
    d.finish();
    try {  // core's own checks, in case they are stricter than the ones above
      core::DisturbanceProgram(channel_count, sample_period_s, {spec});
    } catch (const std::invalid_argument& e) {
      d.fail("", e.what());
    }
    scenario.disturbances.push_back(spec);
  }

  if (root.has("sensors")) {
    YamlMap sensors = root.map("sensors");
    scenario.sensor_seed = static_cast<std::uint64_t>(
        sensors.integer("seed", 0, std::numeric_limits<std::int64_t>::max()));
    if (sensors.has("gap")) scenario.gap_sensor = parse_measurement(sensors.map("gap"), "m");
    if (sensors.has("current")) {
      scenario.current_sensor = parse_measurement(sensors.map("current"), "a");
    }
    sensors.finish();
  }

  if (root.has("actuator")) {
    YamlMap actuator = root.map("actuator");
    const auto [min_v, max_v] = number_pair(actuator, "saturation_v", "min, max");
    scenario.actuator = core::ActuatorSaturation{true, min_v, max_v};
    actuator.finish();
  }

  if (root.has("injection")) {
    scenario.injection = parse_injection(root.map("injection"), channel_count, sample_period_s);
  }
  if (root.has("rotor_speed")) {
    // A run-up or a speed step: the rotor's speed over plant time (which rig can take it is
    // known only where the scenario meets its rig, plant_server's set-up).
    scenario.rotor_speed_line = root.line_of("rotor_speed");
    const YAML::Node list = root.node("rotor_speed");
    if (!list.IsSequence() || list.size() == 0)
      root.fail("rotor_speed", "expected a list of {at_s, speed_rad_s, [ramp_s]}");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string path = "rotor_speed[" + std::to_string(i) + "]";
      if (!list[i].IsMap()) root.fail_at(list[i], path, "expected {at_s, speed_rad_s, [ramp_s]}");
      YamlMap c(list[i], file_name, path, line_of(list[i]));
      core::RotorSpeedChange change;
      change.at_s = c.positive_number("at_s", true);
      change.speed_rad_s = c.number("speed_rad_s");
      if (c.has("ramp_s")) change.ramp_s = c.positive_number("ramp_s", true);
      c.finish();
      scenario.rotor_speed.push_back(change);
      try {
        core::RotorSpeedProfile(0.0, scenario.rotor_speed);
      } catch (const std::invalid_argument& e) {
        c.fail("at_s", e.what());
      }
    }
  }
  root.finish();
  return scenario;
}

Scenario load_scenario(const std::filesystem::path& path, int channel_count,
                       double sample_period_s) {
  return parse_scenario(read_text_file(path), path, channel_count, sample_period_s);
}

}  // namespace maglev::config
