// Scenario files: the shipped examples load into the sources and models they describe, and every
// kind of mistake is reported with the file, the line and the dotted key.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <variant>

#include "config/config_error.h"
#include "config/scenario.h"
#include "tests/config/config_test_util.h"

namespace maglev::config {
namespace {

using testing::expect_config_error;
using testing::line_containing;
using testing::TempDir;

constexpr double kTs = 1e-4;

std::filesystem::path shipped(const std::string& name) {
  return testing::source_dir() / "experiments/scenarios" / name;
}

/// A scenario using every kind and every section, one key per line so lines can be asserted.
const std::string kGood = R"(scenario:
  name: everything
  description: all kinds
disturbances:
  - kind: step
    channel: 0
    amplitude_n: 0.5
    at_s: 2.0
  - kind: sine
    channel: 1
    amplitude_n: 0.1
    frequency_hz: 5
    phase_rad: 0.3
    start_s: 1
    stop_s: 4
  - kind: unbalance
    channels: [0, 1]
    mass_eccentricity_kg_m: 1e-5
    speed_rad_s: 300
    phase_rad: 0
  - kind: white_noise
    channel: 4
    rms_n: 0.05
    band_hz: [0, 20]
    seed: 1
    start_s: 1.0
sensors:
  seed: 7
  gap:
    noise_m: 1e-6
    offset_m: 2e-6
    adc_bits: 12
    full_scale_m: [0, 0.005]
  current:
    noise_a: 1e-3
    adc_bits: 10
    full_scale_a: [-3, 3]
actuator:
  saturation_v: [-24, 24]
)";

TEST(Scenario, GoodFileGivesTheSourcesAndModelsItDescribes) {
  const Scenario s = parse_scenario(kGood, "good.yaml", 5, kTs);
  EXPECT_EQ(s.name, "everything");
  EXPECT_EQ(s.description, "all kinds");
  ASSERT_EQ(s.disturbances.size(), 4u);
  const auto& step = std::get<core::StepForce>(s.disturbances[0]);
  EXPECT_EQ(step.channel, 0);
  EXPECT_EQ(step.amplitude_n, 0.5);
  EXPECT_EQ(step.at_s, 2.0);
  const auto& sine = std::get<core::SineForce>(s.disturbances[1]);
  EXPECT_EQ(sine.channel, 1);
  EXPECT_EQ(sine.frequency_hz, 5.0);
  EXPECT_EQ(sine.phase_rad, 0.3);
  EXPECT_EQ(sine.stop_s, 4.0);
  const auto& unbalance = std::get<core::RotatingUnbalance>(s.disturbances[2]);
  EXPECT_EQ(unbalance.channel_x, 0);
  EXPECT_EQ(unbalance.channel_y, 1);
  EXPECT_EQ(unbalance.mass_eccentricity_kg_m, 1e-5);
  EXPECT_EQ(unbalance.speed_rad_s, 300.0);
  const auto& noise = std::get<core::BandLimitedNoise>(s.disturbances[3]);
  EXPECT_EQ(noise.channel, 4);
  EXPECT_EQ(noise.rms_n, 0.05);
  EXPECT_EQ(noise.psd_n2_per_hz, 0.0);
  EXPECT_EQ(noise.low_hz, 0.0);
  EXPECT_EQ(noise.high_hz, 20.0);
  EXPECT_EQ(noise.filter_order, 4);  // the default
  EXPECT_EQ(noise.seed, 1u);
  EXPECT_EQ(noise.start_s, 1.0);
  EXPECT_EQ(s.sensor_seed, 7u);
  EXPECT_EQ(s.gap_sensor.noise_sigma, 1e-6);
  EXPECT_EQ(s.gap_sensor.offset, 2e-6);
  EXPECT_EQ(s.gap_sensor.adc.bits, 12);
  EXPECT_EQ(s.gap_sensor.adc.max, 0.005);
  EXPECT_EQ(s.current_sensor.adc.bits, 10);
  EXPECT_EQ(s.current_sensor.adc.min, -3.0);
  EXPECT_EQ(s.current_sensor.offset, 0.0);
  EXPECT_TRUE(s.actuator.enabled);
  EXPECT_EQ(s.actuator.min_v, -24.0);
  EXPECT_EQ(s.actuator.max_v, 24.0);
  // And the program built from it says what the file says.
  core::DisturbanceProgram program = s.make_program();
  const core::ChannelArray& f = program.force_at(2.5);
  EXPECT_NEAR(f[0], 0.5 + 1e-5 * 300.0 * 300.0 * std::cos(300.0 * 2.5), 1e-12);
  EXPECT_NEAR(f[1],
              0.1 * std::sin(2.0 * std::numbers::pi * 5.0 * 2.5 + 0.3) +
                  1e-5 * 300.0 * 300.0 * std::sin(300.0 * 2.5),
              1e-12);
  EXPECT_NE(f[4], 0.0);
  EXPECT_FALSE(s.make_sensors().is_ideal());
}

TEST(Scenario, SensorsAndActuatorAreOptionalAndMeanIdeal) {
  const Scenario s =
      parse_scenario("scenario: {name: quiet}\ndisturbances: []\n", "q.yaml", 1, kTs);
  EXPECT_TRUE(s.disturbances.empty());
  EXPECT_TRUE(s.make_sensors().is_ideal());
  EXPECT_FALSE(s.actuator.enabled);
  EXPECT_TRUE(s.make_program().empty());
}

TEST(Scenario, ShippedExamplesLoad) {
  const Scenario ball = load_scenario(shipped("ball_step_force.yaml"), 1, kTs);
  ASSERT_EQ(ball.disturbances.size(), 1u);
  EXPECT_EQ(std::get<core::StepForce>(ball.disturbances[0]).amplitude_n, 0.5);
  EXPECT_EQ(std::get<core::StepForce>(ball.disturbances[0]).until_s, 3.0);
  EXPECT_EQ(ball.gap_sensor.adc.bits, 12);

  // Paper 003: 0–20 Hz noise through unit No. 5, i.e. channel index 4 of the five units.
  const Scenario plate = load_scenario(shipped("flexible_plate_noise.yaml"), 5, kTs);
  ASSERT_EQ(plate.disturbances.size(), 1u);
  const auto& noise = std::get<core::BandLimitedNoise>(plate.disturbances[0]);
  EXPECT_EQ(noise.channel, 4);
  EXPECT_EQ(noise.low_hz, 0.0);
  EXPECT_EQ(noise.high_hz, 20.0);
  EXPECT_EQ(plate.actuator.max_v, 24.0);
  // The plate scenario needs five channels: on the one-channel ball it is refused at its line.
  const std::string text = read_text_file(shipped("flexible_plate_noise.yaml"));
  expect_config_error([&] { load_scenario(shipped("flexible_plate_noise.yaml"), 1, kTs); },
                      shipped("flexible_plate_noise.yaml"), line_containing(text, "channel: 4"),
                      "disturbances[0].channel", "must be in [0, 0]");

  const Scenario amb = load_scenario(shipped("amb_unbalance.yaml"), 2, kTs);
  EXPECT_EQ(std::get<core::RotatingUnbalance>(amb.disturbances[0]).speed_rad_s, 300.0);
}

// A run-up or speed step (paper 002's rotor off its compensator's speed) in plant time.
TEST(Scenario, RotorSpeedChangesAreReadInOrderAndOverlapsRefusedAtTheirLine) {
  const Scenario step = load_scenario(shipped("amb_speed_step.yaml"), 2, kTs);
  ASSERT_EQ(step.rotor_speed.size(), 1u);
  EXPECT_EQ(step.rotor_speed[0].at_s, 12.0);
  EXPECT_EQ(step.rotor_speed[0].speed_rad_s, 282.743);
  EXPECT_EQ(step.rotor_speed[0].ramp_s, 0.2);
  const std::string overlap =
      "scenario: {name: s}\ndisturbances: []\nrotor_speed:\n"
      "  - {at_s: 1, speed_rad_s: 100, ramp_s: 2}\n  - {at_s: 2, speed_rad_s: 50}\n";
  expect_config_error([&] { parse_scenario(overlap, "s.yaml", 2, kTs); }, "s.yaml", 5,
                      "rotor_speed[1].at_s", "after the previous change's ramp");
  expect_config_error(
      [&] {
        parse_scenario(
            "scenario: {name: s}\ndisturbances: []\nrotor_speed:\n"
            "  - {at_s: 1, speed: 100}\n",
            "s.yaml", 2, kTs);
      },
      "s.yaml", 4, "rotor_speed[0].speed_rad_s", "missing required key");
}

struct BadCase {
  const char* from;  // text of kGood to replace
  const char* to;
  const char* line_of;  // the error's line is that of this text in the modified file
  const char* key;
  const char* what;
};

TEST(Scenario, EachMistakeNamesFileLineAndKey) {
  const BadCase cases[] = {
      {"    channel: 0\n    amplitude_n: 0.5", "    channel: 5\n    amplitude_n: 0.5", "channel: 5",
       "disturbances[0].channel", "must be in [0, 4]"},
      {"    at_s: 2.0\n", "    at_s: 2.0\n    ampltude_n: 1\n", "ampltude_n",
       "disturbances[0].ampltude_n", "unknown key"},
      {"    at_s: 2.0\n", "", "  - kind: step", "disturbances[0].at_s", "missing required key"},
      {"  - kind: step", "  - kind: ramp", "kind: ramp", "disturbances[0].kind",
       "unknown kind 'ramp'"},
      {"    frequency_hz: 5\n", "    frequency_hz: 6000\n", "frequency_hz: 6000",
       "disturbances[1].frequency_hz", "Nyquist"},
      {"    stop_s: 4\n", "    stop_s: 0.5\n", "stop_s: 0.5", "disturbances[1].stop_s",
       "must be > start_s"},
      {"channels: [0, 1]", "channels: [0, 7]", "channels: [0, 7]", "disturbances[2].channels[1]",
       "must be in [0, 4]"},
      {"channels: [0, 1]", "channels: [1, 1]", "channels: [1, 1]", "disturbances[2].channels",
       "must be different"},
      {"channels: [0, 1]", "channels: 0", "channels: 0", "disturbances[2].channels",
       "expected two channel indices"},
      {"mass_eccentricity_kg_m: 1e-5", "mass_eccentricity_kg_m: -1e-5", "mass_eccentricity_kg_m",
       "disturbances[2].mass_eccentricity_kg_m", "must be >= 0"},
      {"    rms_n: 0.05\n", "    rms_n: 0.05\n    psd_n2_per_hz: 1e-4\n", "psd_n2_per_hz",
       "disturbances[3].psd_n2_per_hz", "exactly one of"},
      {"    rms_n: 0.05\n", "", "  - kind: white_noise", "disturbances[3].rms_n", "exactly one of"},
      {"band_hz: [0, 20]", "band_hz: [0, 4600]", "band_hz", "disturbances[3].band_hz",
       "below 0.45 x"},
      {"band_hz: [0, 20]", "band_hz: [20, 5]", "band_hz", "disturbances[3].band_hz",
       "second value must be >"},
      {"band_hz: [0, 20]", "band_hz: [0, twenty]", "band_hz", "disturbances[3].band_hz[1]",
       "expected a number"},
      {"    seed: 1\n", "    seed: -1\n", "seed: -1", "disturbances[3].seed", "must be in"},
      {"    seed: 1\n", "    seed: 1\n    filter_order: 9\n", "filter_order",
       "disturbances[3].filter_order", "must be in [1, 8]"},
      {"  seed: 7\n", "", "sensors:", "sensors.seed", "missing required key"},
      {"    adc_bits: 12\n", "", "full_scale_m", "sensors.gap.full_scale_m", "go together"},
      {"    adc_bits: 12\n", "    adc_bits: 40\n", "adc_bits: 40", "sensors.gap.adc_bits",
       "must be in [1, 32]"},
      {"    noise_m: 1e-6\n", "    noise_m: -1e-6\n", "noise_m", "sensors.gap.noise_m",
       "must be >= 0"},
      {"    noise_a: 1e-3\n", "    noise_amps: 1e-3\n", "noise_amps", "sensors.current.noise_amps",
       "unknown key"},
      {"full_scale_a: [-3, 3]", "full_scale_a: [3, -3]", "full_scale_a",
       "sensors.current.full_scale_a", "second value must be >"},
      {"saturation_v: [-24, 24]", "saturation_v: [24]", "saturation_v", "actuator.saturation_v",
       "two numbers"},
      {"actuator:", "actuators:", "actuators:", "actuators", "unknown key"},
      {"  name: everything\n", "", "scenario:", "scenario.name", "missing required key"},
      {"disturbances:\n", "disturbance:\n", "scenario:", "disturbances", "missing required key"},
  };
  TempDir dir;
  int index = 0;
  for (const BadCase& c : cases) {
    SCOPED_TRACE(std::string(c.key) + " <- '" + c.to + "'");
    const std::string text = testing::replaced(kGood, c.from, c.to);
    const auto file = dir.write("bad" + std::to_string(index++) + ".yaml", text);
    expect_config_error([&] { load_scenario(file, 5, kTs); }, file,
                        line_containing(text, c.line_of), c.key, c.what);
  }
}

/// A scenario with nothing but a multisine injection, one key per line.
const std::string kInjection = R"(scenario:
  name: sensitivity
disturbances: []
injection:
  kind: multisine
  channel: 1
  amplitude_v: 0.05
  period_s: 0.2
  band_hz: [5, 100]
  start_s: 1.5
)";

TEST(Scenario, InjectionGivesTheHarmonicsOfItsPeriod) {
  TempDir dir;
  const Scenario s = load_scenario(dir.write("inj.yaml", kInjection), 2, kTs);
  ASSERT_TRUE(s.injection.has_value());
  EXPECT_EQ(s.injection->channel, 1);
  EXPECT_EQ(s.injection->amplitude_v, 0.05);
  EXPECT_EQ(s.injection->start_s, 1.5);
  ASSERT_EQ(s.injection->harmonics.size(), 20u);  // 5, 10, ... 100 Hz
  EXPECT_EQ(s.injection->harmonics.front(), 1);
  EXPECT_EQ(s.injection->harmonics.back(), 20);
  EXPECT_EQ(s.make_injection().period_samples(), 2000u);
  EXPECT_TRUE(s.disturbances.empty());

  // An explicit list, each a harmonic of 1/period_s; log spacing in a band.
  const Scenario listed = load_scenario(
      dir.write("list.yaml",
                testing::replaced(kInjection, "band_hz: [5, 100]", "frequencies_hz: [5, 35, 400]")),
      2, kTs);
  EXPECT_EQ(listed.injection->harmonics, (std::vector<int>{1, 7, 80}));
  const Scenario logged = load_scenario(
      dir.write("log.yaml", testing::replaced(kInjection, "band_hz: [5, 100]",
                                              "band_hz: [5, 500]\n  lines_per_decade: 10")),
      2, kTs);
  ASSERT_GE(logged.injection->harmonics.size(), 18u);
  EXPECT_LE(logged.injection->harmonics.size(), 21u);
  EXPECT_EQ(logged.injection->harmonics.front(), 1);
  EXPECT_EQ(logged.injection->harmonics.back(), 100);

  // Without the block: no injection.
  EXPECT_FALSE(load_scenario(shipped("ball_step_force.yaml"), 1, kTs).injection.has_value());
  EXPECT_TRUE(load_scenario(shipped("ball_step_force.yaml"), 1, kTs).make_injection().empty());
}

TEST(Scenario, EachInjectionMistakeNamesFileLineAndKey) {
  const BadCase cases[] = {
      {"  kind: multisine", "  kind: chirp", "kind: chirp", "injection.kind", "unknown kind"},
      {"  channel: 1", "  channel: 2", "channel: 2", "injection.channel", "must be in [0, 1]"},
      {"  amplitude_v: 0.05", "  amplitude_v: 0", "amplitude_v", "injection.amplitude_v",
       "must be > 0"},
      {"  amplitude_v: 0.05", "  amplitude_n: 0.05", "injection:", "injection.amplitude_v",
       "missing required key"},
      {"  period_s: 0.2", "  period_s: 0.20005", "period_s", "injection.period_s", "whole number"},
      {"  band_hz: [5, 100]", "  band_hz: [0, 100]", "band_hz", "injection.band_hz",
       "must be > 0 Hz"},
      {"  band_hz: [5, 100]", "  band_hz: [5, 6000]", "band_hz", "injection.band_hz", "Nyquist"},
      {"  band_hz: [5, 100]", "  band_hz: [1, 4]", "band_hz", "injection.band_hz", "no harmonic"},
      {"  band_hz: [5, 100]", "  band_hz: [5, 100]\n  frequencies_hz: [5]", "frequencies_hz",
       "injection.frequencies_hz", "exactly one of"},
      {"  band_hz: [5, 100]\n", "", "injection:", "injection.band_hz", "exactly one of"},
      {"  band_hz: [5, 100]", "  frequencies_hz: [5, 12]", "frequencies_hz",
       "injection.frequencies_hz", "not a harmonic of 1/period_s; nearest 10 Hz"},
      {"  band_hz: [5, 100]", "  frequencies_hz: [10, 5]", "frequencies_hz",
       "injection.frequencies_hz", "strictly ascending"},
      {"  band_hz: [5, 100]", "  frequencies_hz: [5, x]", "frequencies_hz",
       "injection.frequencies_hz[1]", "expected a number"},
      {"  band_hz: [5, 100]", "  frequencies_hz: [5]\n  lines_per_decade: 3", "lines_per_decade",
       "injection.lines_per_decade", "band_hz only"},
      {"  start_s: 1.5", "  start_s: 1.5\n  stop_s: 1.0", "stop_s", "injection.stop_s",
       "must be > start_s"},
      {"  start_s: 1.5", "  start_s: 1.5\n  offset_v: 1", "offset_v", "injection.offset_v",
       "unknown key"},
  };
  TempDir dir;
  int index = 0;
  for (const BadCase& c : cases) {
    SCOPED_TRACE(std::string(c.key) + " <- '" + c.to + "'");
    const std::string text = testing::replaced(kInjection, c.from, c.to);
    const auto file = dir.write("bad" + std::to_string(index++) + ".yaml", text);
    expect_config_error([&] { load_scenario(file, 2, kTs); }, file,
                        line_containing(text, c.line_of), c.key, c.what);
  }
}

TEST(Scenario, SyntaxErrorsAndMissingFilesAreConfigErrors) {
  TempDir dir;
  const auto file = dir.write("broken.yaml", "scenario: {name: x\ndisturbances: []\n");
  EXPECT_THROW(load_scenario(file, 1, kTs), ConfigError);
  EXPECT_THROW(load_scenario(dir.path() / "absent.yaml", 1, kTs), ConfigError);
  const auto list = dir.write("list.yaml", "scenario: {name: x}\ndisturbances: {kind: step}\n");
  expect_config_error([&] { load_scenario(list, 1, kTs); }, list, 2, "disturbances",
                      "expected a list");
}

}  // namespace
}  // namespace maglev::config
