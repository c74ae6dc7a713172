// The shipped rig loads with the paper's parameters, and every kind of mistake in a rig file is
// reported with the file, the line and the key.
#include <gtest/gtest.h>

#include "config/rig_config.h"
#include "config_test_util.h"
#include "core/ball/ball_plant.h"

namespace maglev::config {
namespace {

using testing::expect_config_error;
using testing::line_containing;
using testing::portable_rig_text;
using testing::replaced;
using testing::TempDir;

TEST(RigConfig, ShippedBallRigLoadsWithPaperParameters) {
  const RigConfig rig = load_rig(testing::shipped_rig());
  EXPECT_EQ(rig.name, "ball");
  EXPECT_EQ(rig.model, "ball");
  EXPECT_DOUBLE_EQ(rig.sample_period_s, 1e-4);
  EXPECT_DOUBLE_EQ(rig.ball.mass_kg, 0.8);
  EXPECT_DOUBLE_EQ(rig.ball.coil_turns, 500);
  EXPECT_DOUBLE_EQ(rig.ball.core_area_m2, 3e-4);
  EXPECT_DOUBLE_EQ(rig.ball.operating_gap_m, 1.6e-3);
  EXPECT_DOUBLE_EQ(rig.ball.support_gap_m, 3e-3);
  EXPECT_FALSE(rig.ball.inductance_override_h.has_value());  // `inductance_h:` left empty
  EXPECT_NEAR(rig.ball.inductance_h(), 0.02915, 1e-5);       // seeds README erratum
  EXPECT_EQ(rig.ball.rk4_substeps, 4);
  EXPECT_DOUBLE_EQ(rig.limits.voltage_min_v, -30);
  EXPECT_DOUBLE_EQ(rig.limits.voltage_max_v, 30);
  EXPECT_DOUBLE_EQ(rig.limits.current_max_a, 3.0);
  EXPECT_EQ(rig.guard.hold_ticks, 50);
  EXPECT_DOUBLE_EQ(rig.guard.lockstep_timeout_s, 0.05);
  EXPECT_DOUBLE_EQ(rig.guard.landed_tolerance_m, 2e-5);
  EXPECT_DOUBLE_EQ(rig.guard.landing_overshoot_m, 2e-4);
  EXPECT_EQ(rig.guard.landed_confirm_ticks, 100);
  EXPECT_TRUE(std::filesystem::is_regular_file(rig.guard.fallback_controller));
  EXPECT_EQ(rig.guard.fallback_controller.filename(), "ball_pd.yaml");
  EXPECT_DOUBLE_EQ(rig.reference_rate_m_s, 0.004);
  ASSERT_EQ(rig.channels.size(), 1u);
  EXPECT_EQ(rig.channels[0], "gap");
  // Kept verbatim for the record, and small enough for PlantInfo.rig_yaml.
  EXPECT_EQ(rig.yaml_text, read_text_file(testing::shipped_rig()));
  EXPECT_LE(rig.yaml_text.size(), kMaxRigYamlLength);
}

TEST(RigConfig, InductanceGivenOverridesTheDerivedValue) {
  TempDir dir;
  const auto file = dir.write(
      "rig.yaml", replaced(portable_rig_text(), "inductance_h:  ", "inductance_h: 0.0291"));
  const RigConfig rig = load_rig(file);
  ASSERT_TRUE(rig.ball.inductance_override_h.has_value());
  EXPECT_DOUBLE_EQ(*rig.ball.inductance_override_h, 0.0291);
}

TEST(RigConfig, MakePlantBuildsTheBallAtRest) {
  const RigConfig rig = load_rig(testing::shipped_rig());
  const auto plant = make_plant(rig);
  ASSERT_NE(plant, nullptr);
  EXPECT_EQ(plant->kind(), "ball");
  EXPECT_EQ(plant->channel_count(), 1);
  EXPECT_TRUE(plant->is_landed());
  const auto& ball = dynamic_cast<const core::BallPlant&>(*plant);
  EXPECT_NEAR(ball.equilibrium_current_a(1.6e-3), 0.9326, 1e-4);  // seeds README
}

/// One bad edit of the shipped rig and the error it must produce.
struct BadRig {
  const char* name;
  const char* from;
  const char* to;
  const char* key;          ///< expected dotted key
  const char* line_marker;  ///< text on the expected line (after the edit)
  const char* what;         ///< expected fragment of the message
};

class BadRigFile : public ::testing::TestWithParam<BadRig> {};

TEST_P(BadRigFile, NamesFileLineAndKey) {
  const BadRig& bad = GetParam();
  TempDir dir;
  const std::string text = replaced(portable_rig_text(), bad.from, bad.to);
  const auto file = dir.write("rig.yaml", text);
  const int line = line_containing(text, bad.line_marker);
  ASSERT_GT(line, 0);
  expect_config_error([&] { load_rig(file); }, file, line, bad.key, bad.what);
}

INSTANTIATE_TEST_SUITE_P(
    Errors, BadRigFile,
    ::testing::Values(
        BadRig{"NegativeMass", "mass_kg: 0.8", "mass_kg: -0.8", "ball.mass_kg", "mass_kg", "> 0"},
        BadRig{"ZeroResistance", "coil_resistance_ohm: 10", "coil_resistance_ohm: 0",
               "ball.coil_resistance_ohm", "coil_resistance_ohm", "> 0"},
        BadRig{"SupportNotBelowOperatingGap", "support_gap_m: 3.0e-3", "support_gap_m: 1.0e-3",
               "ball.support_gap_m", "support_gap_m", "operating_gap_m"},
        BadRig{"VoltageRangeInverted", "voltage_max_v: 30", "voltage_max_v: -40",
               "limits.voltage_max_v", "voltage_max_v", "> voltage_min_v"},
        BadRig{"VoltageMinEqualsMax", "voltage_min_v: -30", "voltage_min_v: 30",
               "limits.voltage_min_v", "voltage_min_v", "<= 0"},
        BadRig{"UnknownKeyIsATypo", "  mass_kg: 0.8", "  mass_kg: 0.8\n  colour: red",
               "ball.colour", "colour", "unknown key"},
        BadRig{"MisspelledKeyIsMissingRequired", "  mass_kg: 0.8", "  mas_kg: 0.8", "ball.mass_kg",
               "ball:", "missing required key"},
        BadRig{"WrongTypeText", "rk4_substeps: 4", "rk4_substeps: four", "ball.rk4_substeps",
               "rk4_substeps", "expected an integer"},
        BadRig{"WrongTypeFraction", "hold_ticks: 50", "hold_ticks: 2.5", "guard.hold_ticks",
               "hold_ticks", "expected an integer"},
        BadRig{"WrongTypeMapping", "gravity_m_s2: 9.8", "gravity_m_s2: {x: 1}", "ball.gravity_m_s2",
               "gravity_m_s2", "expected a number"},
        BadRig{"NotFinite", "gravity_m_s2: 9.8", "gravity_m_s2: .nan", "ball.gravity_m_s2",
               "gravity_m_s2", "finite"},
        BadRig{"DuplicateKey", "  coil_turns: 500", "  coil_turns: 500\n  coil_turns: 600",
               "ball.coil_turns", "coil_turns: 600", "duplicate key"},
        BadRig{"UnknownModel", "model: ball", "model: plate7", "rig.model", "plate7",
               "unknown model"},
        BadRig{"ChannelCountMismatch", "channels: [gap]", "channels: [gap, gap2]", "channels",
               "channels:", "1 channel"},
        BadRig{"FallbackMissing", "fallback_controller: /", "fallback_controller: /nonexistent",
               "guard.fallback_controller", "fallback_controller", "no such file"},
        BadRig{"LandedToleranceTooLarge", "landed_tolerance_m: 2.0e-5",
               "landed_tolerance_m: 2.0e-3", "guard.landed_tolerance_m", "landed_tolerance_m",
               "support_gap_m - operating_gap_m"},
        BadRig{"LandingOvershootNotPositive", "landing_overshoot_m: 2.0e-4",
               "landing_overshoot_m: -1.0e-4", "guard.landing_overshoot_m", "landing_overshoot_m",
               "> 0"},
        BadRig{"LandedConfirmTicksZero", "landed_confirm_ticks: 100", "landed_confirm_ticks: 0",
               "guard.landed_confirm_ticks", "landed_confirm_ticks", "must be in [1,"},
        BadRig{"SyntaxError", "  mass_kg: 0.8", "  mass_kg: 0.8: 1", "(syntax)", "mass_kg", ""}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(RigConfig, MissingFileIsAConfigError) {
  try {
    load_rig("/nonexistent/rig.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file, "/nonexistent/rig.yaml");
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(RigConfig, UnknownKeyMessageListsTheKnownOnes) {
  TempDir dir;
  const auto file =
      dir.write("rig.yaml", replaced(portable_rig_text(), "  hold_ticks: 50", "  hold_tick: 50"));
  try {
    load_rig(file);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    // hold_ticks is required, so the misspelling surfaces as the missing key first.
    EXPECT_EQ(e.key, "guard.hold_ticks");
  }
  const auto extra = dir.write("extra.yaml", portable_rig_text() + "operator: alice\n");
  try {
    load_rig(extra);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key, "operator");
    EXPECT_NE(std::string(e.what()).find("sample_period_s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace maglev::config
