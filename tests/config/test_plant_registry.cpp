// Every shipped rig loads through the plant registry, builds its simulator and linearises; the
// actuator block selects the power stage, and its mistakes name file, line and key.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <span>
#include <vector>

#include "config/controller_config.h"
#include "config/controller_registry.h"
#include "config/plant_registry.h"
#include "config/rig_config.h"
#include "config_test_util.h"
#include "core/ball/ball_plant.h"

namespace maglev::config {
namespace {

using testing::portable_rig_text;
using testing::replaced;
using testing::TempDir;

TEST(PlantRegistry, EveryShippedRigLoadsBuildsAndLinearises) {
  int rigs = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(testing::source_dir() / "config/rigs")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const RigConfig rig = load_rig(entry.path());
    ++rigs;
    ASSERT_NE(rig.plant_type, nullptr);
    EXPECT_EQ(rig.plant_type->name, rig.model);
    EXPECT_EQ(rig.channel_count(), static_cast<int>(rig.channels.size()));
    for (const ChannelTravel& t : rig.travel) {
      EXPECT_LT(t.magnet_face_gap_m, t.operating_gap_m);
      EXPECT_LT(t.operating_gap_m, t.support_gap_m);
    }
    const auto plant = make_plant(rig);
    EXPECT_EQ(plant->channel_count(), rig.channel_count());
    EXPECT_EQ(plant->kind(), rig.model);
    EXPECT_TRUE(plant->is_landed()) << "a fresh simulator rests on its support";
    const core::LinearModel lin = linearize_rig(rig);
    EXPECT_EQ(lin.B.cols(), rig.channel_count());
    EXPECT_EQ(lin.C.rows(), rig.channel_count());
    // Every levitation rig is open-loop unstable: that is why it needs a controller.
    const Eigen::VectorXcd poles = lin.A.eigenvalues();
    EXPECT_GT(poles.real().maxCoeff(), 1.0);
  }
  EXPECT_GE(rigs, 2);
}

// What the plant-local guard relies on: each rig's fallback controller, built on the rig, lifts
// the simulated body off its support to the operating gap along the rig's reference ramp and
// holds it there (one-sample delay, as plant_server applies it).
TEST(PlantRegistry, ChannelModelsAreOneSisoModelPerChannelAtTheRigsOperatingPoint) {
  // The decentralised design models of maglev-design: one single-input single-output model per
  // channel, at the channel's operating gap, holding it with the very command the coupled
  // linearisation holds it with (a design's `bias: equilibrium` comes from the latter), and
  // unstable where each model's documented approximation says.
  for (const auto& entry :
       std::filesystem::directory_iterator(testing::source_dir() / "config/rigs")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const RigConfig rig = load_rig(entry.path());
    const core::LinearModel full = linearize_rig(rig);
    const std::vector<core::LinearModel> models = channel_models_of_rig(rig);
    ASSERT_EQ(static_cast<int>(models.size()), rig.channel_count());
    for (std::size_t c = 0; c < models.size(); ++c) {
      const core::LinearModel& m = models[c];
      ASSERT_EQ(m.input_count(), 1);
      ASSERT_EQ(m.output_count(), 1);
      EXPECT_DOUBLE_EQ(m.x_op[0], rig.travel[c].operating_gap_m);
      EXPECT_NEAR(m.u_op[0], full.u_op[static_cast<Eigen::Index>(c)],
                  1e-9 * std::max(1.0, std::abs(full.u_op[static_cast<Eigen::Index>(c)])));
      const Eigen::VectorXcd poles = m.A.eigenvalues();
      double unstable = 0.0;
      int count = 0;
      for (const std::complex<double>& p : poles) {
        if (p.real() > 0.0) {
          unstable = p.real();
          ++count;
        }
      }
      EXPECT_EQ(count, 1);
      if (rig.model == "magnet_plate") {
        // Paper 001's quarter mass: sqrt(2g/(X + x0)) with X = 5 mm, x0 = 2.8 mm.
        EXPECT_NEAR(unstable, std::sqrt(2.0 * 9.8 / 7.8e-3), 1e-6 * unstable);
      } else if (rig.model == "amb_rotor") {
        EXPECT_NEAR(unstable, 200.0, 1e-9);  // sqrt(ks/m) of the 1-DOF axis
      } else if (rig.model == "flexible_plate") {
        // The local mass puts each unit's instability at or beyond the plate's fastest unstable
        // local mode, where the weight share would put it at sqrt(2g/(X + x0)) = 62 rad/s.
        double fastest = 0.0;
        for (const std::complex<double>& p : full.A.eigenvalues()) {
          fastest = std::max(fastest, p.real());
        }
        std::printf("  unit %zu: channel model unstable at %.4g rad/s, plate's fastest %.4g\n", c,
                    unstable, fastest);
        EXPECT_GE(unstable, fastest);
        EXPECT_LT(unstable, 1.5 * fastest);
      }
    }
  }
}

TEST(PlantRegistry, EveryRigsFallbackControllerLevitatesItsSimulator) {
  for (const auto& entry :
       std::filesystem::directory_iterator(testing::source_dir() / "config/rigs")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const RigConfig rig = load_rig(entry.path());
    const auto controller = make_controller(load_controller(rig.guard.fallback_controller), rig);
    ASSERT_EQ(controller->channel_count(), rig.channel_count());
    auto plant = make_plant(rig);
    const int n = rig.channel_count();
    const double ts = rig.sample_period_s;
    double ramp_s = 0.0;
    for (const ChannelTravel& t : rig.travel)
      ramp_s = std::max(ramp_s, (t.support_gap_m - t.operating_gap_m) / rig.reference_rate_m_s);
    const int ticks = static_cast<int>((ramp_s + 1.5) / ts);
    core::PlantSignals s;
    core::ChannelArray next_v{};
    std::vector<double> applied_v(static_cast<std::size_t>(n), 0.0);
    double worst_error_m = 0.0;
    for (int k = 0; k < ticks; ++k) {
      plant->measure(s);
      s.channel_count = n;
      s.seq = static_cast<std::uint64_t>(k);
      const double t_s = k * ts;
      for (int c = 0; c < n; ++c) {
        const ChannelTravel& t = rig.travel[static_cast<std::size_t>(c)];
        s.reference_m[c] =
            std::max(t.operating_gap_m, t.support_gap_m - rig.reference_rate_m_s * t_s);
        s.applied_voltage_v[c] = applied_v[static_cast<std::size_t>(c)];
        if (t_s > ramp_s + 1.0)
          worst_error_m =
              std::max(worst_error_m, std::abs(s.gap_m[c] - t.operating_gap_m) / t.operating_gap_m);
      }
      controller->track(s);
      controller->step(s, std::span<double>(next_v.data(), static_cast<std::size_t>(n)));
      plant->advance(applied_v, ts);
      for (int c = 0; c < n; ++c) applied_v[static_cast<std::size_t>(c)] = next_v[c];
    }
    EXPECT_FALSE(plant->is_landed());
    EXPECT_LT(worst_error_m, 0.01) << "relative gap error in the last 0.5 s";
    std::printf("%-16s %-15s fallback %-20s holds within %.3f %% of the operating gap\n",
                rig.name.c_str(), rig.model.c_str(), std::string(controller->kind()).c_str(),
                100.0 * worst_error_m);
  }
}

TEST(PlantRegistry, UnknownModelListsTheKnownOnes) {
  TempDir dir;
  const auto file = dir.write("rig.yaml", replaced(portable_rig_text(), "model: ball", "model: x"));
  try {
    load_rig(file);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key, "rig.model");
    for (const PlantType& type : plant_types())
      EXPECT_NE(std::string(e.what()).find(type.name), std::string::npos) << e.what();
  }
}

TEST(PlantRegistry, CurrentAmplifierActuatorDrivesTheBallByCurrent) {
  TempDir dir;
  const std::string amp =
      "  kind: current_amplifier\n  transconductance_a_per_v: 0.5\n"
      "  bandwidth_rad_s: 3000\n  current_limit_a: 2.5\n  supply_voltage_v: 30";
  const std::string text = replaced(portable_rig_text(), "  kind: voltage", amp);
  const RigConfig rig = load_rig(dir.write("rig.yaml", text));
  EXPECT_EQ(rig.actuator.kind, core::DriveKind::kCurrentAmplifier);
  EXPECT_DOUBLE_EQ(rig.actuator.transconductance_a_per_v, 0.5);
  // The command that holds the ball is I/G, and the linearised current pole is the amplifier's.
  const core::LinearModel lin = linearize_rig(rig);
  const double current_a = rig.ball.equilibrium_current_a(rig.ball.operating_gap_m);
  EXPECT_NEAR(lin.u_op[0], current_a / 0.5, 1e-12);
  EXPECT_NEAR(lin.A(2, 2), -3000.0, 1e-9);
  // The simulator settles its coil current at G·u.
  auto plant = make_plant(rig);
  const double command_v[1] = {1.0};
  for (int k = 0; k < 200; ++k) plant->advance(command_v, 1e-4);
  core::PlantSignals s;
  plant->measure(s);
  EXPECT_NEAR(s.coil_current_a[0], 0.5, 1e-6);
}

void expect_rig_error(const std::filesystem::path& file, const std::string& key,
                      const std::string& what) {
  try {
    load_rig(file);
    ADD_FAILURE() << "no ConfigError (expected " << key << ")";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file, file.string());
    EXPECT_GT(e.line, 0) << e.what();
    EXPECT_EQ(e.key, key) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(PlantRegistry, ActuatorMistakesNameTheKey) {
  TempDir dir;
  expect_rig_error(
      dir.write("kind.yaml", replaced(portable_rig_text(), "  kind: voltage", "  kind: magic")),
      "actuator.kind", "voltage or current_amplifier");
  expect_rig_error(dir.write("missing.yaml", replaced(portable_rig_text(), "  kind: voltage",
                                                      "  kind: current_amplifier")),
                   "actuator.transconductance_a_per_v", "");
  expect_rig_error(dir.write("extra.yaml", replaced(portable_rig_text(), "  kind: voltage",
                                                    "  kind: voltage\n  bandwidth_rad_s: 10")),
                   "actuator.bandwidth_rad_s", "unknown key");
}

}  // namespace
}  // namespace maglev::config

namespace maglev::config {
namespace {

/// The shipped flexible-plate rig with its fallback path made absolute (it may live in a temp dir).
std::string portable_flexible_plate_text() {
  return testing::replaced(
      read_text_file(testing::source_dir() / "config/rigs/flexible_plate.yaml"),
      "../controllers/flexible_plate_pid.yaml",
      testing::shipped_controller("flexible_plate_pid.yaml").string());
}

struct BadPlacement {
  const char* name;
  const char* from;
  const char* to;
  const char* key;
  const char* what;
};

class BadFlexiblePlatePlacement : public ::testing::TestWithParam<BadPlacement> {};

// Unit and magnet positions (what maglev-layout writes) are checked at load, at their line,
// rather than failing later when the plant is built.
TEST_P(BadFlexiblePlatePlacement, NamesFileLineAndKey) {
  const BadPlacement& bad = GetParam();
  testing::TempDir dir;
  const std::string text = testing::replaced(portable_flexible_plate_text(), bad.from, bad.to);
  const auto file = dir.write("rig.yaml", text);
  testing::expect_config_error([&] { load_rig(file); }, file,
                               testing::line_containing(text, bad.to), bad.key, bad.what);
}

INSTANTIATE_TEST_SUITE_P(
    Errors, BadFlexiblePlatePlacement,
    ::testing::Values(
        BadPlacement{"UnitOffTheGrid", "[0.150, 0.120], [0.650, 0.120]",
                     "[0.155, 0.120], [0.650, 0.120]", "flexible_plate.unit_positions_m[1]",
                     "is not a node of the 0.01 m grid"},
        BadPlacement{"UnitOffThePlate", "[0.650, 0.480]]", "[0.650, 0.610]]",
                     "flexible_plate.unit_positions_m[4]", "off the 0.8 x 0.6 m plate"},
        BadPlacement{"UnitsCollinear",
                     "[[0.400, 0.300], [0.150, 0.120], [0.650, 0.120], [0.150, 0.480], [0.650, "
                     "0.480]]",
                     "[[0.100, 0.300], [0.250, 0.300], [0.400, 0.300], [0.550, 0.300], [0.700, "
                     "0.300]]",
                     "flexible_plate.unit_positions_m", "collinear"},
        BadPlacement{"UnitsCoincide", "[0.650, 0.480]]", "[0.150, 0.480]]",
                     "flexible_plate.unit_positions_m", "same position"},
        BadPlacement{"MagnetOffThePlate", "permanent_magnets_m: []",
                     "permanent_magnets_m: [[0.3, 0.2], [0.9, 0.2]]",
                     "flexible_plate.permanent_magnets_m[1]", "off the 0.8 x 0.6 m plate"}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace maglev::config
