// What plant_server builds from a rig file before its loop starts: the loop's settings carry
// every guard value of the file, PlantInfo announces the rig's widest gap range, the backend is
// the simulator (wrapped by a scenario when given) and the fallback is the rig's safety law.
#include <gtest/gtest.h>

#include <stdexcept>

#include "config/rig_config.h"
#include "plant_server/disturbed_rig.h"
#include "plant_server/plant_setup.h"

namespace maglev::plant_server {
namespace {

std::filesystem::path source_path(const char* relative) {
  return std::filesystem::path(MAGLEV_SOURCE_DIR) / relative;
}

TEST(PlantSetup, LoopSettingsCarryTheRigFilesGuardAndLimits) {
  const config::RigConfig rig = config::load_rig(source_path("config/rigs/plate1.yaml"));
  const LoopSettings s = loop_settings(rig);
  EXPECT_DOUBLE_EQ(s.sample_period_s, rig.sample_period_s);
  EXPECT_EQ(s.guard.hold_ticks, rig.guard.hold_ticks);
  EXPECT_DOUBLE_EQ(s.guard.supervisor_timeout_s, rig.guard.supervisor_timeout_s);
  EXPECT_DOUBLE_EQ(s.guard.lockstep_timeout_s, rig.guard.lockstep_timeout_s);
  EXPECT_DOUBLE_EQ(s.guard.landing_rate_m_s, rig.guard.landing_rate_m_s);
  EXPECT_DOUBLE_EQ(s.guard.landed_tolerance_m, rig.guard.landed_tolerance_m);
  EXPECT_DOUBLE_EQ(s.guard.landing_overshoot_m, rig.guard.landing_overshoot_m);
  EXPECT_EQ(s.guard.landed_confirm_ticks, rig.guard.landed_confirm_ticks);
  EXPECT_DOUBLE_EQ(s.voltage_limits.min_v, rig.limits.voltage_min_v);
  EXPECT_DOUBLE_EQ(s.voltage_limits.max_v, rig.limits.voltage_max_v);
  EXPECT_DOUBLE_EQ(s.current_max_a, rig.limits.current_max_a);
  ASSERT_EQ(rig.channel_count(), 4);
  for (int c = 0; c < 4; ++c) EXPECT_DOUBLE_EQ(s.support_gap_m[c], rig.travel[c].support_gap_m);
  for (int c = 4; c < core::kMaxChannels; ++c) EXPECT_EQ(s.support_gap_m[c], 0.0);
}

TEST(PlantSetup, ClockModesByName) {
  EXPECT_EQ(parse_clock_mode("realtime"), ClockMode::kRealtime);
  EXPECT_EQ(parse_clock_mode("lockstep"), ClockMode::kLockstep);
  EXPECT_EQ(parse_clock_mode("paced"), ClockMode::kPaced);
  EXPECT_THROW(parse_clock_mode("fast"), std::invalid_argument);
}

TEST(PlantSetup, SimulatedBallWithoutScenario) {
  const config::RigConfig rig = config::load_rig(source_path("config/rigs/ball.yaml"));
  const RigAssembly a = assemble_rig(rig, RigIo{});
  ASSERT_NE(a.backend, nullptr);
  EXPECT_EQ(a.backend->channel_count(), 1);
  EXPECT_EQ(a.udp, nullptr);
  EXPECT_EQ(a.scenario, nullptr);
  EXPECT_TRUE(a.scenario_name.empty());
  core::PlantSignals s;
  ASSERT_TRUE(a.backend->read(s));
  EXPECT_NEAR(s.gap_m[0], rig.travel[0].support_gap_m, 1e-12);  // at rest on its support
}

TEST(PlantSetup, ScenarioWrapsTheSimulator) {
  const config::RigConfig rig = config::load_rig(source_path("config/rigs/ball.yaml"));
  RigIo io;
  io.scenario = source_path("experiments/scenarios/ball_step_force.yaml");
  const RigAssembly a = assemble_rig(rig, io);
  ASSERT_NE(a.scenario, nullptr);
  EXPECT_EQ(static_cast<RigBackend*>(a.scenario), a.backend.get());
  EXPECT_EQ(a.scenario_name, "ball_step_force");
  EXPECT_EQ(a.disturbance_count, 1u);
  EXPECT_NE(a.scenario_yaml.find("ball_step_force"), std::string::npos);
}

TEST(PlantSetup, AnInjectionScenarioHandsTheLoopItsMultisine) {
  const config::RigConfig rig = config::load_rig(source_path("config/rigs/ball.yaml"));
  RigIo io;
  io.scenario = source_path("experiments/scenarios/ball_sensitivity.yaml");
  const RigAssembly a = assemble_rig(rig, io);
  ASSERT_NE(a.scenario, nullptr);
  EXPECT_EQ(a.disturbance_count, 0u);
  ASSERT_FALSE(a.injection.empty());
  EXPECT_EQ(a.injection.channel(), 0);
  EXPECT_EQ(a.injection.sample_period_s(), rig.sample_period_s);
  // Without one, nothing to inject.
  io.scenario = source_path("experiments/scenarios/ball_step_force.yaml");
  EXPECT_TRUE(assemble_rig(rig, io).injection.empty());
}

TEST(PlantSetup, BadIoIsRefused) {
  const config::RigConfig rig = config::load_rig(source_path("config/rigs/ball.yaml"));
  RigIo io;
  io.kind = "serial";
  EXPECT_THROW(assemble_rig(rig, io), std::invalid_argument);
  io.kind = "udp";
  io.device = "no-port-here";
  EXPECT_THROW(assemble_rig(rig, io), std::invalid_argument);
}

TEST(PlantSetup, FallbackIsTheRigsSafetyController) {
  const config::RigConfig rig = config::load_rig(source_path("config/rigs/plate1.yaml"));
  const auto fallback = make_fallback_controller(rig);
  ASSERT_NE(fallback, nullptr);
  EXPECT_EQ(fallback->channel_count(), rig.channel_count());
  EXPECT_DOUBLE_EQ(fallback->sample_period_s(), rig.sample_period_s);
}

TEST(PlantSetup, PlantInfoAnnouncesTheRig) {
  const config::RigConfig rig = config::load_rig(source_path("config/rigs/plate1.yaml"));
  const RigAssembly a = assemble_rig(rig, RigIo{});
  const transport::wire::PlantInfo info = plant_info(rig, "paced", a);
  EXPECT_EQ(info.rig(), "plate1");
  EXPECT_EQ(info.model(), rig.model);
  EXPECT_EQ(info.mode(), "paced");
  EXPECT_EQ(info.channel_count(), 4u);
  EXPECT_EQ(info.hold_ticks(), static_cast<std::uint32_t>(rig.guard.hold_ticks));
  EXPECT_DOUBLE_EQ(info.sample_period_s(), rig.sample_period_s);
  EXPECT_DOUBLE_EQ(info.current_max_a(), rig.limits.current_max_a);
  double widest_min = 1.0, widest_max = 0.0;
  for (const auto& t : rig.travel) {
    widest_min = std::min(widest_min, t.magnet_face_gap_m);
    widest_max = std::max(widest_max, t.support_gap_m);
  }
  EXPECT_DOUBLE_EQ(info.gap_min_m(), widest_min);
  EXPECT_DOUBLE_EQ(info.gap_max_m(), widest_max);
  EXPECT_DOUBLE_EQ(info.operating_gap_m(), rig.travel[0].operating_gap_m);
  ASSERT_EQ(info.channel_names().size(), rig.channels.size());
  EXPECT_EQ(info.channel_names()[0], rig.channels[0]);
  EXPECT_EQ(info.rig_yaml(), rig.yaml_text);
  EXPECT_STREQ(info.scenario_name().c_str(), "");
}

}  // namespace
}  // namespace maglev::plant_server
