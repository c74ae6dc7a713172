// Every plant model of the papers runs the whole system, not only the ball: for each rig,
// supervisor + plant_server (lockstep) + the rig's decentralised PID controller_node over real
// DDS levitate the body from its support to the operating gaps on every channel and hold it.
// Plate 2 runs plate 1's controller (paper 001's plate swap is a
// rig change only), and the flexible plate runs under paper 003's 0–20 Hz noise scenario, whose
// force must be on the trace, sample for sample, with the RMS the scenario asks for.
#include <cmath>
#include <limits>
#include <ostream>

#include "system_fixture.h"

namespace maglev::testing {
namespace {

namespace wire = transport::wire;

struct RigCase {
  const char* rig;
  const char* controller_id;
  const char* controller_yaml;
  const char* scenario;     // "" for none
  double hold_tolerance_m;  // largest |gap − reference| allowed on any channel while holding
  double scenario_rms_n;    // expected RMS of the last channel's recorded force (0: none)
};

// Readable test names in ctest instead of the parameter's bytes.
void PrintTo(const RigCase& c, std::ostream* os) { *os << c.rig; }

class RigModels : public SystemTest, public ::testing::WithParamInterface<RigCase> {
 public:
  RigModels() {
    rig_ = GetParam().rig;
    supervisor_config_ = "config/supervisor/" + rig_ + ".yaml";
    if (*GetParam().scenario != '\0')
      plant_extra_args_ = {"--scenario", source_file(GetParam().scenario)};
  }
};

TEST_P(RigModels, LevitatesInLockstepAndHoldsEveryChannel) {
  const RigCase& c = GetParam();
  const std::uint64_t lev = levitate_with(c.controller_id, c.controller_yaml);
  ASSERT_NE(lev, 0u) << "never levitated";
  // The reference ramps 3 mm at 4 mm/s (0.75 s), then 1.5 s to settle, then 1 s held.
  constexpr std::uint64_t kSettled = 22500, kHeld = 10000;
  ASSERT_TRUE(wait_until([&] { return observer_->last_seq() > lev + kSettled + kHeld; }, 180))
      << "plant time did not advance";
  const auto ticks = observer_->ticks();
  double worst_m = 0.0, sum_f2 = 0.0;
  std::size_t held = 0, with_force = 0;
  for (const auto& t : ticks) {
    if (t.seq <= lev + kSettled || t.seq > lev + kSettled + kHeld) continue;
    ++held;
    EXPECT_EQ(t.plant_mode, wire::PLANT_MODE_LEVITATE) << "at seq " << t.seq;
    worst_m = std::max(worst_m, t.worst_error_m);
    if (!std::isnan(t.last_channel_force_n)) {
      ++with_force;
      sum_f2 += t.last_channel_force_n * t.last_channel_force_n;
    }
  }
  EXPECT_EQ(held, kHeld) << "the lossless trace missed ticks";
  EXPECT_LT(worst_m, c.hold_tolerance_m);
  const wire::SupervisorState state = observer_->state();
  EXPECT_EQ(state.state(), wire::SUPERVISOR_STATE_LEVITATING);
  std::printf("%s: held %zu ticks, worst |gap - ref| over all channels %.2f um\n", c.rig, held,
              1e6 * worst_m);
  if (c.scenario_rms_n > 0.0) {
    ASSERT_EQ(with_force, held) << "the trace must carry the scenario with every sample";
    const double rms_n = std::sqrt(sum_f2 / static_cast<double>(with_force));
    std::printf("%s: recorded disturbance RMS %.4f N (scenario: %.4f N)\n", c.rig, rms_n,
                c.scenario_rms_n);
    // 1 s of 0–20 Hz noise holds about 40 independent samples: ±35 % is a 2.2σ band.
    EXPECT_NEAR(rms_n, c.scenario_rms_n, 0.35 * c.scenario_rms_n);
  } else {
    EXPECT_EQ(with_force, 0u) << "no scenario, no scenario record";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Papers, RigModels,
    ::testing::Values(
        RigCase{"plate1", "plate_pid", "config/controllers/plate_pid.yaml", "", 5e-5, 0.0},
        RigCase{"plate2", "plate_pid", "config/controllers/plate_pid.yaml", "", 5e-5, 0.0},
        RigCase{"amb_1dof", "amb_pid", "config/controllers/amb_pid.yaml", "", 5e-6, 0.0},
        // Gyroscopic rotor spinning at 50 Hz with its unbalance: the PID leaves a 3.4 µm whirl.
        RigCase{"amb_2dof", "amb_2dof_pid", "config/controllers/amb_2dof_pid.yaml", "", 1e-5, 0.0},
        RigCase{"flexible_plate", "flexible_plate_pid",
                "config/controllers/flexible_plate_pid.yaml",
                "experiments/scenarios/flexible_plate_noise.yaml", 3e-4, 0.05}),
    [](const auto& info) { return std::string(info.param.rig); });

}  // namespace
}  // namespace maglev::testing
