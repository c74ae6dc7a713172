// config/amb_rotor_type: the `amb_rotor:` block of the two AMB rigs, strict reading, and the
// registry entry's travel, linearisation (gap coordinates) and simulator.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <filesystem>
#include <string>

#include "config/amb_rotor_type.h"
#include "config/config_error.h"
#include "config/yaml_map.h"

namespace maglev::config {
namespace {

const std::filesystem::path kRigs = std::filesystem::path(MAGLEV_SOURCE_DIR) / "config" / "rigs";

core::AmbRotorParameters parse_block(const std::string& text, const std::string& file) {
  const YAML::Node root_node = parse_yaml_text(text, file);
  YamlMap root(root_node, file, "", 1);
  YamlMap block = root.map("amb_rotor");
  const auto parsed = amb_rotor_plant_type().parse(block);
  block.finish();
  return dynamic_cast<const AmbRotorPlantParameters&>(*parsed).rotor;
}

core::AmbRotorParameters parse_rig_file(const std::string& name) {
  const std::filesystem::path path = kRigs / name;
  return parse_block(read_text_file(path), path.string());
}

core::CoilDriveParameters rig_amplifier() {  // the rigs' actuator block
  core::CoilDriveParameters d;
  d.kind = core::DriveKind::kCurrentAmplifier;
  d.transconductance_a_per_v = 1.0;
  d.bandwidth_rad_s = 3000.0;
  d.current_limit_a = 3.0;
  d.supply_voltage_v = 60.0;
  return d;
}

TEST(AmbRotorConfig, ReadsBothRigs) {
  const core::AmbRotorParameters one = parse_rig_file("amb_1dof.yaml");
  EXPECT_EQ(one.dof, 1);
  EXPECT_DOUBLE_EQ(one.ks_n_per_m, 4.0e4);
  EXPECT_DOUBLE_EQ(one.gyroscopic_ratio(), 0.0);
  const core::AmbRotorParameters two = parse_rig_file("amb_2dof.yaml");
  EXPECT_EQ(two.dof, 2);
  EXPECT_DOUBLE_EQ(two.gyroscopic_ratio(), 0.3);
  EXPECT_DOUBLE_EQ(two.eccentricity_m, 1e-5);
  EXPECT_DOUBLE_EQ(two.rotor_speed_rad_s, 314.159);
}

TEST(AmbRotorConfig, TravelLinearisationAndSimulatorAgree) {
  AmbRotorPlantParameters parameters;
  parameters.rotor = parse_rig_file("amb_2dof.yaml");
  const PlantType& type = amb_rotor_plant_type();
  const auto travel = type.travel(parameters);
  ASSERT_EQ(travel.size(), 2u);
  EXPECT_DOUBLE_EQ(travel[0].support_gap_m, 7.5e-4);
  EXPECT_DOUBLE_EQ(travel[1].magnet_face_gap_m, 2.5e-4);
  const core::LinearModel lin = type.linearize(parameters, rig_amplifier());
  ASSERT_EQ(lin.state_count(), 6);
  EXPECT_DOUBLE_EQ(lin.x_op[0], 5e-4);
  EXPECT_DOUBLE_EQ(lin.C(0, 0), 1.0);  // output = gap, state = gap
  // More current closes the gap: d(gap velocity)/d(current) = −ki/m.
  EXPECT_DOUBLE_EQ(lin.A(2, 4), -40.0);
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(lin.A).eigenvalues();
  EXPECT_NEAR(eig.real().maxCoeff(), std::sqrt(4e4 - 0.25 * 94.2477 * 94.2477), 1e-6);
  auto plant = type.build(parameters, rig_amplifier());
  core::PlantSignals s;
  plant->measure(s);
  EXPECT_EQ(s.channel_count, 2);
  EXPECT_DOUBLE_EQ(s.gap_m[0], travel[0].support_gap_m);
  EXPECT_TRUE(plant->is_landed());
}

std::string with_line(const std::string& base, const std::string& from, const std::string& to) {
  std::string text = base;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  return text;
}

TEST(AmbRotorConfig, IsStrict) {
  const std::string text = read_text_file(kRigs / "amb_1dof.yaml");
  EXPECT_THROW(parse_block(with_line(text, "mass_kg:", "mas_kg:"), "t.yaml"), ConfigError);
  EXPECT_THROW(parse_block(with_line(text, "dof: 1", "dof: 3"), "t.yaml"), ConfigError);
  EXPECT_THROW(parse_block(with_line(text, "clearance_m: 2.5e-4", "clearance_m: 6e-4"), "t.yaml"),
               ConfigError);
  EXPECT_THROW(
      parse_block(with_line(text, "current_model: coil", "current_model: magic"), "t.yaml"),
      ConfigError);
  // Exactly one of ε and m·ε.
  EXPECT_THROW(parse_block(with_line(text, "eccentricity_m: 0 ",
                                     "eccentricity_m: 0\n  unbalance_mass_kg_m: 1e-5 "),
                           "t.yaml"),
               ConfigError);
  const core::AmbRotorParameters u =
      parse_block(with_line(text, "eccentricity_m: 0 ", "unbalance_mass_kg_m: 2e-5 "), "t.yaml");
  EXPECT_DOUBLE_EQ(u.eccentricity_m, 2e-5);  // m = 1 kg
  // Gyroscopics on one axis make no sense.
  EXPECT_THROW(parse_block(with_line(text, "polar_inertia_kg_m2: 0 ", "polar_inertia_kg_m2: 0.1 "),
                           "t.yaml"),
               ConfigError);
  try {
    parse_block(with_line(text, "ks_n_per_m: 4.0e4", "ks_n_per_m: -4.0e4"), "t.yaml");
    FAIL() << "negative ks accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("amb_rotor.ks_n_per_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace maglev::config
