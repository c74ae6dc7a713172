// ISO 14839-3 sensitivity measured on the running loop (issue 14): supervisor + plant_server
// (lockstep, under the shipped multisine injection scenario) + the rig's controller_node over
// real DDS levitate the ball (servo) and the AMB rotor (PID); the supervisor records; the review
// tool estimates S = V/D at every line from the recording and its |S|max must be within 10 % of
// the sampled-loop model's (ZOH plant, one-sample delay, the registry's controller), in the same
// zone. maglev-review's command line is run on the same file, with an SVG.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <regex>

#include "config/controller_config.h"
#include "config/rig_config.h"
#include "system_fixture.h"
#include "tools/review/recording.h"
#include "tools/review/sensitivity.h"
#include "tools/review/sensitivity_model.h"

namespace maglev::testing {
namespace {

namespace wire = transport::wire;

struct SensitivityCase {
  const char* rig;
  const char* controller_id;  // the rig's default controller (config/supervisor/<rig>.yaml)
  const char* controller_yaml;
  const char* scenario;
  std::uint64_t run_ticks;  // after the first LEVITATE tick: the lift, settling, whole periods
};

void PrintTo(const SensitivityCase& c, std::ostream* os) { *os << c.rig; }

class Sensitivity : public SystemTest, public ::testing::WithParamInterface<SensitivityCase> {
 public:
  Sensitivity() {
    rig_ = GetParam().rig;
    supervisor_config_ = "config/supervisor/" + rig_ + ".yaml";
    plant_extra_args_ = {"--scenario", source_file(GetParam().scenario)};
  }
};

/// Estimates S from `recording`, sets it against the model of `controller_yaml` on `rig`, and
/// runs maglev-review's command line on the same file (table, SVG, its own 10 % check, and
/// bad input refused with exit 2).
void check_sensitivity(const std::filesystem::path& recording, const std::string& rig,
                       const std::string& controller_yaml, const std::filesystem::path& work_dir) {
  const review::Recording rec = review::load_recording(recording.string());
  EXPECT_EQ(rec.missing_samples, 0u);
  const review::SensitivityEstimate e = review::estimate_sensitivity(rec, {});
  const review::SensitivityPrediction model = review::predict_sensitivity(
      config::load_rig(source_file("config/rigs/" + rig + ".yaml")),
      config::load_controller(source_file(controller_yaml)), e.injected_channel, e.frequency_hz);
  std::printf("%s: %s", rig.c_str(), review::sensitivity_report(e, &model).c_str());
  EXPECT_GE(e.periods_used, 2u);
  EXPECT_LT(e.period_spread, 1e-3) << "the periods differ: not a periodic steady state";
  // Line by line too: |S|max alone hardly tells the ball's laws apart (tests/tools).
  double worst_line = 0.0;
  for (std::size_t i = 0; i < e.s.size(); ++i) {
    worst_line =
        std::max(worst_line, std::abs(e.s[i] - model.lines[i].s) / std::abs(model.lines[i].s));
  }
  std::printf("%s: worst line differs from the model by %.3f %%\n", rig.c_str(),
              100.0 * worst_line);
  EXPECT_LT(worst_line, 0.02);
  const double predicted = model.margins.peak_sensitivity;
  EXPECT_NEAR(e.peak, predicted, 0.10 * predicted);
  EXPECT_EQ(e.zone, model.margins.zone);

  const std::filesystem::path svg = work_dir / "sensitivity.svg";
  const CommandResult cli =
      run_command({binary("maglev-review"), "sensitivity", recording.string(), "--rig",
                   source_file("config/rigs/" + rig + ".yaml"), "--controller",
                   source_file(controller_yaml), "-o", svg.string(), "--tolerance", "10"},
                  work_dir.string(), 60);
  EXPECT_EQ(cli.exit_code, 0) << cli.output;
  EXPECT_NE(cli.output.find("|S|max model"), std::string::npos) << cli.output;
  EXPECT_NE(cli.output.find("same zone"), std::string::npos) << cli.output;
  ASSERT_TRUE(std::filesystem::exists(svg));
  EXPECT_GT(std::filesystem::file_size(svg), 2000u);
  // A recording that cannot answer is bad input: exit 2, no SVG.
  const std::filesystem::path none = work_dir / "none.svg";
  const CommandResult refused =
      run_command({binary("maglev-review"), "sensitivity", recording.string(), "--settle", "100",
                   "-o", none.string()},
                  work_dir.string(), 60);
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_FALSE(std::filesystem::exists(none));
}

TEST_P(Sensitivity, MeasuredOnTheRunningLoopMatchesTheSampledLoopModel) {
  const SensitivityCase& c = GetParam();
  const std::uint64_t lev = levitate_with(c.controller_id, c.controller_yaml);
  ASSERT_NE(lev, 0u) << "never levitated";
  ASSERT_TRUE(wait_until([&] { return observer_->last_seq() > lev + c.run_ticks; }, 120))
      << "plant time did not advance";
  EXPECT_EQ(observer_->state().state(), wire::SUPERVISOR_STATE_LEVITATING)
      << "the injection must not trip the supervisor";
  const std::filesystem::path recording = stop_and_get_recording();
  ASSERT_FALSE(recording.empty());
  check_sensitivity(recording, rig_, c.controller_yaml, work_dir_);
}

INSTANTIATE_TEST_SUITE_P(
    Rigs, Sensitivity,
    ::testing::Values(
        // 1.4 mm lift at 4 mm/s (0.35 s), 0.5 s settling, then whole 0.5 s periods.
        SensitivityCase{"ball", "servo", "config/controllers/ball_servo.yaml",
                        "experiments/scenarios/ball_sensitivity.yaml", 26000},
        SensitivityCase{"amb_1dof", "amb_pid", "config/controllers/amb_pid.yaml",
                        "experiments/scenarios/amb_sensitivity.yaml", 30000}),
    [](const auto& info) { return std::string(info.param.rig); });

/// The injection is a voltage, so it runs on real rig I/O too: plant_server --io udp drives
/// maglev-rig-emulator (float32 volts on the wire, RIG_PROTOCOL.md), the servo levitates the
/// ball through it, and the sensitivity measured from the recording is the same sampled loop's.
class UdpSensitivity : public SystemTest {};

TEST_F(UdpSensitivity, ThroughRigIoTheBallMeasuresLikeTheModel) {
  start_supervisor();
  ASSERT_TRUE(wait_until([&] { return observer_->state().heartbeat() > 0; }, 20))
      << "no supervisor heartbeat";
  processes_["emulator"] =
      std::make_unique<Process>("emulator",
                                std::vector<std::string>{binary("maglev-rig-emulator"), "--rig",
                                                         source_file("config/rigs/ball.yaml"),
                                                         "--port", "0", "--watchdog-ms", "5000"},
                                work_dir_.string(), (work_dir_ / "emulator.log").string());
  std::uint16_t port = 0;
  ASSERT_TRUE(wait_until(
      [&] {
        std::smatch m;
        const std::string log = processes_["emulator"]->log();
        if (!std::regex_search(log, m, std::regex("listening on 127\\.0\\.0\\.1:([0-9]+)")))
          return false;
        port = static_cast<std::uint16_t>(std::stoi(m[1]));
        return true;
      },
      20))
      << "emulator did not start";
  processes_["plant_server"] = std::make_unique<Process>(
      "plant_server",
      std::vector<std::string>{
          binary("plant_server"), "--rig", source_file("config/rigs/ball.yaml"), "--mode",
          "lockstep", "--lockstep-timeout", "0.5", "--io", "udp", "--device",
          "127.0.0.1:" + std::to_string(port), "--io-timeout-us", "500000", "--scenario",
          source_file("experiments/scenarios/ball_sensitivity.yaml")},
      work_dir_.string(), (work_dir_ / "plant_server.log").string());
  ASSERT_TRUE(wait_until([&] { return observer_->state().last_plant_seq() > 0; }, 30))
      << "the supervisor never heard from the plant";
  observer_->watch_plant(*participant_);
  start_controller("servo", "config/controllers/ball_servo.yaml");
  arm();
  ASSERT_EQ(ctl({"levitate"}).exit_code, 0);
  const std::uint64_t lev = wait_for_levitation(60);
  ASSERT_NE(lev, 0u) << "never levitated";
  ASSERT_TRUE(wait_until([&] { return observer_->last_seq() > lev + 26000; }, 120))
      << "plant time did not advance";
  const std::filesystem::path recording = stop_and_get_recording();
  ASSERT_FALSE(recording.empty());
  check_sensitivity(recording, "ball", "config/controllers/ball_servo.yaml", work_dir_);
}

}  // namespace
}  // namespace maglev::testing
