// maglev-experiment on real processes in lockstep: a paper's experiment file runs to its report
// with the numbers the paper's claims need, and a bad file starts nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/common/test_domain.h"
#include "tools/process/child_process.h"

namespace maglev::experiment {
namespace {

namespace fs = std::filesystem;

struct RunOutcome {
  int exit_code = -1;
  std::string output;
  nlohmann::json report;
};

class ExperimentRun : public ::testing::Test {
 protected:
  void SetUp() override {
    out_ = fs::temp_directory_path() /
           ("maglev_experiment_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(out_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(out_);
  }

  RunOutcome run(const std::string& experiment) {
    RunOutcome r;
    const auto result = process::run_command(
        {MAGLEV_EXPERIMENT_BIN, "run", std::string(MAGLEV_SOURCE_DIR) + "/" + experiment, "--out",
         out_.string(), "--domain", std::to_string(test_support::process_test_domain())},
        MAGLEV_SOURCE_DIR, 240);
    r.exit_code = result.exit_code;
    r.output = result.output;
    std::ifstream in(out_ / "report.json");
    if (in) r.report = nlohmann::json::parse(in);
    return r;
  }

  static const nlohmann::json& row(const RunOutcome& r, const std::string& name) {
    for (const auto& row : r.report["rows"]) {
      if (row["name"] == name) return row;
    }
    static const nlohmann::json none;
    ADD_FAILURE() << "no row '" << name << "' in\n" << r.output;
    return none;
  }

  fs::path out_;
};

// Paper 000: the servo's step as its poles give it on the physical model (seeds README: about
// 0.10 s to 2 %, no overshoot), no steady-state error, a bumpless switch, nothing lost.
TEST_F(ExperimentRun, Paper000BallStepsAndSwitchAsThePolesSay) {
  const auto r = run("experiments/000_ball.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(r.report["passed"]) << r.output;
  EXPECT_EQ(r.report["missing_samples"], 0);
  EXPECT_TRUE(r.report["trips"].empty());
  const auto& settling = row(r, "servo step settling time (2 %)");
  EXPECT_GT(settling["ours"].get<double>(), 0.09);
  EXPECT_LT(settling["ours"].get<double>(), 0.13);
  EXPECT_LT(row(r, "servo step overshoot")["ours"].get<double>(), 0.5);
  EXPECT_LT(std::abs(row(r, "switch servo -> pd voltage jump")["ours"].get<double>()), 0.5);
  EXPECT_TRUE(fs::exists(out_ / "servo_step.svg"));
  EXPECT_TRUE(fs::exists(out_ / "report.md"));
  int recordings = 0;
  for (const auto& e : fs::directory_iterator(out_ / "recordings"))
    recordings += e.path().extension() == ".mcap";
  EXPECT_EQ(recordings, 1);
}

// Paper 002 on the spinning 2-DOF rotor: the compensator switched in live removes the 50 Hz
// whirl (eq. 33) and the current ripples with the rotating force; the rotor then lands, which
// it never did before the plant learnt that a round touchdown bearing stops it short of each
// axis' support.
TEST_F(ExperimentRun, Paper002UnbalanceCompensationRemovesTheWhirlAndTheRotorLands) {
  const auto r = run("experiments/002_amb_unbalance.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double before = row(r, "PID: whirl amplitude x at 50 Hz")["ours"].get<double>();
  const double after = row(r, "compensated: whirl amplitude x at 50 Hz")["ours"].get<double>();
  EXPECT_GT(before, 0.1);  // um
  EXPECT_LT(after, 1e-3 * before);
  EXPECT_NEAR(row(r, "compensated: current ripple x at 50 Hz")["ours"].get<double>(), 24.67, 1.0);
  // Slowed to 45 Hz by the scenario, the 50 Hz compensator lets the whirl back, at 45 Hz.
  EXPECT_GT(row(r, "slowed to 45 Hz: whirl amplitude x at 45 Hz")["ours"].get<double>(), 0.1);
  EXPECT_LT(row(r, "slowed to 45 Hz: whirl amplitude x at 50 Hz")["ours"].get<double>(), 0.01);
  EXPECT_NE(r.output.find("landed"), std::string::npos) << r.output;
}

// ISO 14839-3 on the running loop through the runner: |S|max within 10 % of the model of the
// same sampled loop, in the same zone (the estimator itself: tests/tools/test_sensitivity.cpp).
TEST_F(ExperimentRun, TheBallsSensitivityMatchesTheModelOfTheSameLoop) {
  const auto r = run("experiments/000_ball_sensitivity.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto& peak = row(r, "|S|max, servo loop");
  EXPECT_TRUE(peak["within"].get<bool>()) << r.output;
  EXPECT_NEAR(peak["ours"].get<double>(), peak["reference"].get<double>(),
              0.1 * peak["reference"].get<double>());
  EXPECT_NE(peak["note"].get<std::string>().find("zone A, model zone A"), std::string::npos);
  EXPECT_TRUE(fs::exists(out_ / "sensitivity_ch0.svg"));
}

TEST_F(ExperimentRun, ABadFileStartsNothing) {
  const fs::path bad =
      fs::temp_directory_path() / ("bad_experiment_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(bad) << "experiment: {name: bad, paper: '000'}\n"
                     << "rig: " << MAGLEV_SOURCE_DIR << "/config/rigs/ball.yaml\n"
                     << "supervisor: " << MAGLEV_SOURCE_DIR << "/config/supervisor/ball.yaml\n"
                     << "controllers: [" << MAGLEV_SOURCE_DIR
                     << "/config/controllers/ball_pd.yaml]\n"
                     << "sequence:\n  - {do: step, offset_m: 1.0e-4}\n  - levitate\n  - land\n";
  const auto result = process::run_command(
      {MAGLEV_EXPERIMENT_BIN, "run", bad.string(), "--out", out_.string()}, MAGLEV_SOURCE_DIR, 60);
  fs::remove(bad);
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find(":6: sequence[0]: a reference step cannot happen here"),
            std::string::npos)
      << result.output;
  EXPECT_NE(result.output.find("nothing was started"), std::string::npos);
  EXPECT_FALSE(fs::exists(out_ / "logs"));
}

}  // namespace
}  // namespace maglev::experiment
