// The registry's `pid` and `state_space` types: the shipped files load, build on the ball rig
// and levitate the nonlinear ball; bad design blocks fail with file:line: key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "config/config_error.h"
#include "config/controller_config.h"
#include "config/controller_registry.h"
#include "core/ball/ball_plant.h"
#include "tests/core/closed_loop.h"

namespace maglev::config {
namespace {

namespace fs = std::filesystem;

fs::path shipped(const std::string& name) {
  return fs::path(MAGLEV_SOURCE_DIR) / "config/controllers" / name;
}

/// Lifts the ball from its support along a 0.5 s ramp to the operating gap, then pulls it down
/// with 1 N: the law must hold the gap with zero static error.
void levitate(const std::string& file, const std::string& expected_kind) {
  const ControllerConfig config = load_controller(shipped(file));
  const RigConfig rig = load_design_rig(config);
  std::unique_ptr<core::Controller> controller = make_controller(config, rig);
  EXPECT_EQ(controller->kind(), expected_kind);
  core::BallPlant plant(rig.ball);
  plant.reset_to_rest();
  const double support_m = rig.ball.support_gap_m, gap_m = rig.ball.operating_gap_m;
  core::testing::ClosedLoop loop(plant, rig.sample_period_s, 0.0);
  auto ramp = [=](double t_s) {
    return support_m + std::clamp(t_s / 0.5, 0.0, 1.0) * (gap_m - support_m);
  };
  loop.run(15000, ramp, {controller.get()}, 0);
  EXPECT_FALSE(plant.is_landed()) << file;
  EXPECT_GT(loop.min_gap_m, 0.5e-3) << file;  // never near the magnet face
  EXPECT_NEAR(plant.state().gap_m, gap_m, 1e-8) << file;
  const std::array<double, 1> force_n{1.0};
  plant.set_disturbance_force_n(force_n);
  loop.run(15000, ramp, {controller.get()}, 0);
  EXPECT_NEAR(plant.state().gap_m, gap_m, 1e-8) << file;
}

TEST(LinearControllers, ShippedPidLevitatesTheBall) { levitate("ball_pid.yaml", "pid"); }

TEST(LinearControllers, ShippedStateSpaceLevitatesTheBall) {
  levitate("ball_state_space.yaml", "state_space");
}

TEST(LinearControllers, BothAreRegistered) {
  EXPECT_NE(find_controller_type("pid"), nullptr);
  EXPECT_NE(find_controller_type("state_space"), nullptr);
}

class BadFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("maglev_linear_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  /// `file` from config/controllers with `from` replaced by `to`, written next to a copy of the
  /// rig reference so that `rig: ../rigs/ball.yaml` still resolves.
  fs::path variant(const std::string& file, const std::string& from, const std::string& to) {
    std::ifstream in(shipped(file));
    std::stringstream text;
    text << in.rdbuf();
    std::string yaml = text.str();
    const auto at = yaml.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) yaml.replace(at, from.size(), to);
    const std::string rig = (fs::path(MAGLEV_SOURCE_DIR) / "config/rigs/ball.yaml").string();
    const auto rig_at = yaml.find("../rigs/ball.yaml");
    yaml.replace(rig_at, std::string("../rigs/ball.yaml").size(), rig);
    const fs::path out = dir_ / file;
    std::ofstream(out) << yaml;
    return out;
  }
  /// The ConfigError of loading and building `path`.
  ConfigError failure(const fs::path& path) {
    try {
      const ControllerConfig config = load_controller(path);
      make_controller(config, load_design_rig(config));
    } catch (const ConfigError& e) {
      return e;
    }
    ADD_FAILURE() << path << " loaded";
    return ConfigError("", 0, "", "");
  }
  fs::path dir_;
};

TEST_F(BadFile, PidGainListOfWrongLength) {
  const ConfigError e =
      failure(variant("ball_pid.yaml", "kp_v_per_m: 8437.87", "kp_v_per_m: [8437.87, 1.0]"));
  EXPECT_EQ(e.key, "design.kp_v_per_m");
  EXPECT_GT(e.line, 0);
  EXPECT_NE(std::string(e.what()).find("rig has 1 channels"), std::string::npos) << e.what();
}

TEST_F(BadFile, PidBiasGivenTwice) {
  const ConfigError e =
      failure(variant("ball_pid.yaml", "bias: equilibrium", "bias: equilibrium\n  bias_v: 9"));
  EXPECT_EQ(e.key, "design.bias_v");
}

TEST_F(BadFile, PidAntiWindupBeyondOneOverTs) {
  const ConfigError e =
      failure(variant("ball_pid.yaml", "anti_windup_per_s: 10000", "anti_windup_per_s: 20000"));
  EXPECT_EQ(e.key, "design.anti_windup_per_s");
  EXPECT_GT(e.line, 0);
}

TEST_F(BadFile, StateSpaceRaggedMatrixNamesTheRow) {
  const ConfigError e =
      failure(variant("ball_state_space.yaml", "A: [[0, 0], [0, -3000]]", "A: [[0, 0],\n  [0]]"));
  EXPECT_EQ(e.key, "design.A[1]");
  EXPECT_NE(std::string(e.what()).find("has 1 entries, row 0 has 2"), std::string::npos);
}

TEST_F(BadFile, StateSpaceShapeMismatch) {
  const ConfigError e =
      failure(variant("ball_state_space.yaml", "B: [[1], [3000]]", "B: [[1], [3000], [1]]"));
  EXPECT_EQ(e.key, "design.A");
  EXPECT_NE(std::string(e.what()).find("B"), std::string::npos) << e.what();
}

TEST_F(BadFile, StateSpaceUnknownDiscretisation) {
  const ConfigError e =
      failure(variant("ball_state_space.yaml", "discretise: tustin", "discretise: euler"));
  EXPECT_EQ(e.key, "design.discretise");
}

TEST_F(BadFile, StateSpaceDiscreteMatricesLoadToo) {
  // The discrete form: a static gain of zero order is not allowed to have the wrong Dd size.
  const ConfigError e = failure(
      variant("ball_state_space.yaml",
              "A: [[0, 0], [0, -3000]]\n  B: [[1], [3000]]\n  C: [[51793.9, -211420.2]]\n  D: "
              "[[219858.07]]\n  discretise: tustin",
              "Ad: [[1]]\n  Bd: [[0.1]]\n  Cd: [[1]]\n  Dd: [[1, 2]]"));
  EXPECT_EQ(e.key, "design.Ad");
  EXPECT_NE(std::string(e.what()).find("Dd"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace maglev::config
