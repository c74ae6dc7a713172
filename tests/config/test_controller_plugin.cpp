// Controller plugins through the loader: a good one flies the ball in simulation, and every way
// a library or its file can be wrong is a ConfigError that says which, at the file's line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "config/controller_registry.h"
#include "config/plugin_library.h"
#include "config/rig_config.h"
#include "tests/config/config_test_util.h"

namespace maglev::config {
namespace {

using testing::TempDir;

std::string plugin_path(const std::string& name) {
  return std::string(MAGLEV_TEST_PLUGIN_DIR) + "/maglev_controller_" + name + ".so";
}

std::string plugin_yaml(const std::string& type_and_library, const std::string& extra_design = "",
                        const std::string& extra_top = "") {
  return "id: plugged\n" + type_and_library + "rig: " + testing::shipped_rig().string() +
         "\n"
         "sample_period_s: 1.0e-4\n" +
         extra_top +
         "limits:\n"
         "  voltage_min_v: -30\n"
         "  voltage_max_v: 30\n"
         "design:\n"
         "  kp_a_per_m: 738.6\n"
         "  kd_a_s_per_m: 4.758\n"
         "  derivative_filter_s: 3.333e-4\n"
         "  current_loop_bandwidth_rad_s: 1500\n" +
         extra_design;
}

std::string with_library(const std::string& name) {
  return "type: plugin\nlibrary: " + plugin_path(name) + "\n";
}

ConfigError load_error(const TempDir& dir, const std::string& yaml) {
  try {
    load_controller(dir.write("c.yaml", yaml));
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "loaded without error:\n" << yaml;
  return ConfigError("", 0, "", "");
}

TEST(ControllerPlugin, LoadsByLibraryAndReportsTheTypeItRegisters) {
  TempDir dir;
  const ControllerConfig c =
      load_controller(dir.write("c.yaml", plugin_yaml(with_library("test_pd"))));
  EXPECT_EQ(c.type, "test_pd");
  EXPECT_EQ(c.description, "the tests' PD plugin (ball)");
  EXPECT_EQ(c.plugin_library, plugin_path("test_pd"));
  EXPECT_DOUBLE_EQ(c.compute_budget_s, 1e-4);  // one sample period unless the file says
  const auto law = make_controller(c, load_design_rig(c));
  EXPECT_EQ(law->kind(), "test_pd");
  EXPECT_EQ(law->channel_count(), 1);
}

TEST(ControllerPlugin, LoadsByTypeNameFromThePluginPath) {
  TempDir dir;
  ::setenv("MAGLEV_PLUGIN_PATH", ("/nonexistent:" + std::string(MAGLEV_TEST_PLUGIN_DIR)).c_str(),
           1);
  const ControllerConfig c = load_controller(dir.write("c.yaml", plugin_yaml("type: test_pd\n")));
  ::unsetenv("MAGLEV_PLUGIN_PATH");
  EXPECT_EQ(c.type, "test_pd");
  EXPECT_EQ(c.plugin_library,
            std::filesystem::path(MAGLEV_TEST_PLUGIN_DIR) / "maglev_controller_test_pd.so");
}

TEST(ControllerPlugin, AnUnknownTypeSaysWhereItLookedForAPlugin) {
  TempDir dir;
  const ConfigError e = load_error(dir, plugin_yaml("type: lead_lagg\n"));
  EXPECT_EQ(e.key, "type");
  EXPECT_EQ(e.line, 2);
  EXPECT_NE(std::string(e.what()).find("maglev_controller_lead_lagg.so"), std::string::npos)
      << e.what();
  EXPECT_NE(std::string(e.what()).find("MAGLEV_PLUGIN_PATH"), std::string::npos) << e.what();
}

TEST(ControllerPlugin, TheDesignBlockIsReadStrictlyWithLines) {
  TempDir dir;
  // A typo in the plugin's own block is refused at its line, as for a built-in type.
  ConfigError e = load_error(dir, plugin_yaml(with_library("test_pd"), "  kp_typo: 1\n"));
  EXPECT_EQ(e.key, "design.kp_typo");
  EXPECT_EQ(e.line, 14);
  // A missing key, a bad value, and a nested block the plugin reads under the same rules.
  e = load_error(
      dir, plugin_yaml(with_library("test_pd"), "  fault: {kind: explode, after_steps: 1}\n"));
  EXPECT_EQ(e.key, "design.fault.kind");
  EXPECT_NE(std::string(e.what()).find("explode"), std::string::npos);
  e = load_error(dir, plugin_yaml(with_library("test_pd"),
                                  "  fault: {kind: throw, after_steps: 1, colour: red}\n"));
  EXPECT_EQ(e.key, "design.fault.colour");
}

TEST(ControllerPlugin, EveryBadLibraryIsAClearErrorAtItsKey) {
  TempDir dir;
  struct Case {
    std::string library;
    std::string expected;
  };
  const std::filesystem::path text_file = dir.write("notes.so", "this is not ELF\n");
  const std::vector<Case> cases = {
      {dir.path().string() + "/missing.so", "no such plugin library"},
      {text_file.string(), "not a loadable shared library"},
      {plugin_path("not_a_plugin"),
       "not a maglev controller plugin: it does not export "
       "maglev_controller_plugin"},
      {plugin_path("other_abi"),
       "built for controller plugin ABI version 2 (SDK 9.9.9), this "
       "controller_node speaks version 1"},
      {plugin_path("factory_throws"), "the plugin's factory threw: cannot find my calibration"},
      {plugin_path("builtin_name"), "registers the type name 'pd', which is a built-in type"},
  };
  for (const Case& c : cases) {
    const ConfigError e =
        load_error(dir, plugin_yaml("type: plugin\nlibrary: " + c.library + "\n"));
    EXPECT_EQ(e.key, "library") << c.library;
    EXPECT_EQ(e.line, 3) << c.library;
    EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos)
        << "for " << c.library << ": " << e.what();
  }
}

TEST(ControllerPlugin, TypeAndLibraryMustAgree) {
  TempDir dir;
  ConfigError e =
      load_error(dir, plugin_yaml("type: lead_lag\nlibrary: " + plugin_path("test_pd") + "\n"));
  EXPECT_EQ(e.key, "type");
  EXPECT_NE(std::string(e.what()).find("registers type 'test_pd', not 'lead_lag'"),
            std::string::npos)
      << e.what();
  e = load_error(dir, plugin_yaml("type: plugin\n"));
  EXPECT_EQ(e.key, "library");
  e = load_error(dir, plugin_yaml("type: pd\nlibrary: " + plugin_path("test_pd") + "\n"));
  EXPECT_EQ(e.key, "library");
  EXPECT_NE(std::string(e.what()).find("'pd' is built in"), std::string::npos);
}

TEST(ControllerPlugin, ABuildFailureNamesThePluginAtTheDesignKey) {
  TempDir dir;
  // 300 rad/s is slower than the coil's own R/L (343 rad/s): the plugin refuses to build.
  std::string yaml = plugin_yaml(with_library("test_pd"));
  yaml.replace(yaml.find("1500"), 4, "300");
  const ControllerConfig c = load_controller(dir.write("c.yaml", yaml));
  try {
    make_controller(c, load_design_rig(c));
    FAIL() << "built";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key, "design");
    EXPECT_NE(std::string(e.what()).find("plugin 'test_pd'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("below the coil's own R/L"), std::string::npos);
  }
}

TEST(ControllerPlugin, ComputeBudgetIsReadAndChecked) {
  TempDir dir;
  const ControllerConfig c = load_controller(
      dir.write("c.yaml", plugin_yaml(with_library("test_pd"), "", "compute_budget_s: 2.0e-5\n")));
  EXPECT_DOUBLE_EQ(c.compute_budget_s, 2e-5);
  const ConfigError e =
      load_error(dir, plugin_yaml(with_library("test_pd"), "", "compute_budget_s: -1\n"));
  EXPECT_EQ(e.key, "compute_budget_s");
}

TEST(ControllerPlugin, ThePluginLawLevitatesTheSimulatedBall) {
  // The plugin law against the rig's nonlinear simulator, with the one-sample delay of the wire:
  // it lifts the ball from its support along a 4 mm/s reference ramp, holds it at the operating
  // gap, and follows a 0.1 mm step with no static error (its feedforward is the ball's
  // equilibrium current, which is linear in the gap).
  TempDir dir;
  const ControllerConfig c =
      load_controller(dir.write("c.yaml", plugin_yaml(with_library("test_pd"))));
  const RigConfig rig = load_design_rig(c);
  auto law = make_controller(c, rig);
  auto plant = make_plant(rig);
  plant->reset_to_rest();
  const double ts = rig.sample_period_s;
  const double operating_gap_m = rig.travel[0].operating_gap_m;
  const double support_gap_m = rig.travel[0].support_gap_m;
  core::PlantSignals s{};
  std::array<double, 1> u{0.0};
  double hold_error_m = 0.0, step_error_m = 0.0;
  for (int k = 0; k < 30000; ++k) {
    const double reference_m = k < 15000 ? std::max(operating_gap_m, support_gap_m - 0.004 * k * ts)
                                         : operating_gap_m + 1e-4;
    plant->measure(s);
    s.seq = static_cast<std::uint64_t>(k);
    s.reference_m[0] = reference_m;
    s.applied_voltage_v[0] = u[0];
    law->track(s);
    std::array<double, 1> next{};
    law->step(s, next);
    plant->advance(u, ts);
    u = next;
    ASSERT_TRUE(std::isfinite(s.gap_m[0])) << "tick " << k;
    const double error_m = std::abs(s.gap_m[0] - reference_m);
    if (k > 10000 && k < 15000) hold_error_m = std::max(hold_error_m, error_m);
    if (k > 25000) step_error_m = std::max(step_error_m, error_m);
  }
  EXPECT_FALSE(plant->is_landed());
  EXPECT_LT(hold_error_m, 1e-6);
  EXPECT_LT(step_error_m, 1e-6);
}

}  // namespace
}  // namespace maglev::config
