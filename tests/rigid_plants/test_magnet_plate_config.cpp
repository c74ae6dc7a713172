// The "magnet_plate" PlantType: strict reading of the `magnet_plate:` block (presets, overrides,
// errors naming the key), travel, linearisation with the rig's drive, the simulator it builds, and
// the shipped rig files config/rigs/plate{1,2}.yaml.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "config/magnet_plate_type.h"
#include "config/yaml_map.h"

namespace maglev::config {
namespace {

using core::MagnetPlateParameters;

/// Parses the `magnet_plate:` mapping of `text` as the rig loader does (parse, then finish()).
core::MagnetPlateParameters parse_block(const std::string& text) {
  YamlMap root(parse_yaml_text(text, "rig.yaml"), "rig.yaml", "", 1);
  YamlMap block = root.map("magnet_plate");
  const auto parsed = magnet_plate_plant_type().parse(block);
  block.finish();
  return dynamic_cast<const MagnetPlatePlantParameters&>(*parsed).plate;
}

void expect_same(const MagnetPlateParameters& a, const MagnetPlateParameters& b) {
  EXPECT_EQ(a.mass_kg, b.mass_kg);
  EXPECT_EQ(a.side_m, b.side_m);
  EXPECT_EQ(a.thickness_m, b.thickness_m);
  EXPECT_EQ(a.magnet_positions_m, b.magnet_positions_m);
  EXPECT_EQ(a.force_constant_n_m2_per_a2, b.force_constant_n_m2_per_a2);
  EXPECT_EQ(a.gap_offset_m, b.gap_offset_m);
  EXPECT_EQ(a.coil_resistance_ohm, b.coil_resistance_ohm);
  EXPECT_EQ(a.inductance_h, b.inductance_h);
  EXPECT_EQ(a.gravity_m_s2, b.gravity_m_s2);
  EXPECT_EQ(a.operating_gap_m, b.operating_gap_m);
  EXPECT_EQ(a.support_gap_m, b.support_gap_m);
  EXPECT_EQ(a.magnet_face_gap_m, b.magnet_face_gap_m);
  EXPECT_EQ(a.rk4_substeps, b.rk4_substeps);
}

const char* const kFullBlock = R"(magnet_plate:
  mass_kg: 0.6
  side_m: 0.4
  thickness_m: 1.0e-3
  magnet_positions_m: [[0.1, 0.1], [-0.1, 0.1], [-0.1, -0.1], [0.1, -0.1]]
  force_constant_n_m2_per_a2: 9.0e-4
  gap_offset_m: 2.0e-3
  coil_resistance_ohm: 12
  inductance_h: 0.2
  gravity_m_s2: 9.81
  operating_gap_m: 4.0e-3
  support_gap_m: 7.0e-3
  magnet_face_gap_m: 0.5e-3
  rk4_substeps: 2
)";

TEST(MagnetPlateConfig, PresetsAreTheTable2Plates) {
  expect_same(parse_block("magnet_plate:\n  preset: plate1\n"), MagnetPlateParameters::plate1());
  expect_same(parse_block("magnet_plate:\n  preset: plate2\n"), MagnetPlateParameters::plate2());
}

TEST(MagnetPlateConfig, KeysOverrideThePreset) {
  const MagnetPlateParameters p =
      parse_block("magnet_plate:\n  preset: plate1\n  mass_kg: 0.7\n  support_gap_m: 9.0e-3\n");
  MagnetPlateParameters expected = MagnetPlateParameters::plate1();
  expected.mass_kg = 0.7;
  expected.support_gap_m = 9.0e-3;
  expect_same(p, expected);
}

TEST(MagnetPlateConfig, FullBlockWithoutPresetReadsEveryKey) {
  const MagnetPlateParameters p = parse_block(kFullBlock);
  EXPECT_EQ(p.mass_kg, 0.6);
  EXPECT_EQ(p.side_m, 0.4);
  EXPECT_EQ(p.thickness_m, 1.0e-3);
  EXPECT_EQ(p.magnet_positions_m[2][0], -0.1);
  EXPECT_EQ(p.force_constant_n_m2_per_a2, 9.0e-4);
  EXPECT_EQ(p.gap_offset_m, 2.0e-3);
  EXPECT_EQ(p.coil_resistance_ohm, 12.0);
  EXPECT_EQ(p.inductance_h, 0.2);
  EXPECT_EQ(p.gravity_m_s2, 9.81);
  EXPECT_EQ(p.operating_gap_m, 4.0e-3);
  EXPECT_EQ(p.support_gap_m, 7.0e-3);
  EXPECT_EQ(p.magnet_face_gap_m, 0.5e-3);
  EXPECT_EQ(p.rk4_substeps, 2);
}

/// The ConfigError of parsing `text`, or fails the test.
ConfigError error_of(const std::string& text) {
  try {
    parse_block(text);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for\n" << text;
  return ConfigError("", 0, "", "");
}

std::string without_line(const std::string& text, const std::string& key) {
  const std::size_t at = text.find("  " + key + ":");
  return text.substr(0, at) + text.substr(text.find('\n', at) + 1);
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  return text.replace(text.find(from), from.size(), to);
}

TEST(MagnetPlateConfig, ErrorsNameTheKeyAndLine) {
  EXPECT_EQ(error_of(without_line(kFullBlock, "inductance_h")).key, "magnet_plate.inductance_h");
  const ConfigError unknown = error_of("magnet_plate:\n  preset: plate3\n");
  EXPECT_EQ(unknown.key, "magnet_plate.preset");
  EXPECT_EQ(unknown.line, 2);
  EXPECT_EQ(error_of("magnet_plate:\n  preset: plate1\n  mas_kg: 0.5\n").key,
            "magnet_plate.mas_kg");
  EXPECT_EQ(error_of(replaced(kFullBlock, "mass_kg: 0.6", "mass_kg: -0.6")).key,
            "magnet_plate.mass_kg");
  const ConfigError order =
      error_of(replaced(kFullBlock, "support_gap_m: 7.0e-3", "support_gap_m: 3.0e-3"));
  EXPECT_EQ(order.key, "magnet_plate.support_gap_m");
  EXPECT_EQ(order.line, 12);
  EXPECT_EQ(error_of(replaced(kFullBlock, "[[0.1, 0.1], [-0.1, 0.1]", "[[0.1, 0.1]")).key,
            "magnet_plate.magnet_positions_m");
  EXPECT_EQ(error_of(replaced(kFullBlock, "[-0.1, -0.1]", "[-0.1]")).key,
            "magnet_plate.magnet_positions_m[2]");
  // Core's own checks surface too: three magnets on one line.
  const ConfigError collinear =
      error_of(replaced(kFullBlock, "[[0.1, 0.1], [-0.1, 0.1]", "[[0.1, 0.1], [0.0, 0.0]"));
  EXPECT_NE(std::string(collinear.what()).find("collinear"), std::string::npos) << collinear.what();
}

TEST(MagnetPlateConfig, TravelLinearisationAndSimulator) {
  YamlMap root(parse_yaml_text("magnet_plate:\n  preset: plate2\n", "rig.yaml"), "rig.yaml", "", 1);
  YamlMap block = root.map("magnet_plate");
  const PlantType& type = magnet_plate_plant_type();
  EXPECT_EQ(type.name, "magnet_plate");
  const auto parameters = type.parse(block);
  block.finish();
  const std::vector<ChannelTravel> travel = type.travel(*parameters);
  ASSERT_EQ(travel.size(), 4u);
  for (const ChannelTravel& t : travel) {
    EXPECT_EQ(t.operating_gap_m, 5.0e-3);
    EXPECT_EQ(t.support_gap_m, 8.0e-3);
    EXPECT_EQ(t.magnet_face_gap_m, 0.0);
  }
  const core::CoilDriveParameters voltage;
  const core::MagnetPlatePlant reference(MagnetPlateParameters::plate2());
  const core::LinearModel model = type.linearize(*parameters, voltage);
  EXPECT_EQ(model.A, reference.linearize(5.0e-3).A);
  EXPECT_EQ(model.u_op, reference.linearize(5.0e-3).u_op);
  core::CoilDriveParameters amplifier;
  amplifier.kind = core::DriveKind::kCurrentAmplifier;
  amplifier.transconductance_a_per_v = 0.2;
  amplifier.bandwidth_rad_s = 1500.0;
  const core::LinearModel command = type.linearize(*parameters, amplifier);
  EXPECT_DOUBLE_EQ(command.B(6, 0), 300.0);
  EXPECT_NEAR(command.u_op[0], 0.40536 / 0.2, 1e-3);
  const auto plant = type.build(*parameters, amplifier);
  EXPECT_EQ(plant->kind(), "magnet_plate");
  EXPECT_EQ(plant->channel_count(), 4);
  EXPECT_TRUE(plant->is_landed());
  const auto& built = dynamic_cast<const core::MagnetPlatePlant&>(*plant);
  EXPECT_EQ(built.drive().kind, core::DriveKind::kCurrentAmplifier);
  EXPECT_EQ(built.parameters().mass_kg, 0.937);
}

// The shipped rigs: their blocks are the presets they name (the explicit keys document them).
TEST(MagnetPlateConfig, ShippedRigBlocksAreTheTwoPlates) {
  const std::filesystem::path rigs = std::filesystem::path(MAGLEV_SOURCE_DIR) / "config/rigs";
  expect_same(parse_block(read_text_file(rigs / "plate1.yaml")), MagnetPlateParameters::plate1());
  expect_same(parse_block(read_text_file(rigs / "plate2.yaml")), MagnetPlateParameters::plate2());
}

}  // namespace
}  // namespace maglev::config
