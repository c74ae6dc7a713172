// Experiment files: every shipped one checks, and each kind of bad input is refused with its
// file, line and key before anything is started (issue 14 item 5).
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "config/yaml_map.h"
#include "tests/config/config_test_util.h"
#include "tools/experiment/experiment_file.h"

namespace maglev::experiment {
namespace {

using config::ConfigError;
using config::testing::TempDir;

std::filesystem::path source(const std::string& relative) {
  return std::filesystem::path(MAGLEV_SOURCE_DIR) / relative;
}

// A valid experiment on the ball with two controllers; tests replace parts of it.
std::string ball_experiment(const std::string& sequence = "", const std::string& report = "") {
  return "experiment: {name: t, paper: '000'}\n"
         "rig: " +
         source("config/rigs/ball.yaml").string() + "\n" +
         "supervisor: " + source("config/supervisor/ball.yaml").string() + "\n" +
         "controllers:\n"
         "  - " +
         source("config/controllers/ball_servo.yaml").string() + "\n" + "  - " +
         source("config/controllers/ball_pd.yaml").string() + "\n" + "sequence:\n" +
         (sequence.empty() ? "  - levitate\n"
                             "  - {do: step, offset_m: 5.0e-4, label: s}\n"
                             "  - {do: hold, for_s: 1.0}\n"
                             "  - {do: activate, controller: pd, label: w}\n"
                             "  - land\n"
                           : sequence) +
         (report.empty() ? "" : "report:\n" + report);
}

ConfigError refused(const TempDir& dir, const std::string& text) {
  const auto file = dir.write("experiment.yaml", text);
  try {
    check_experiment(load_experiment(file));
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file, file.string());
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return ConfigError("", 0, "", "");
}

TEST(ExperimentFile, EveryShippedExperimentChecks) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(source("experiments"))) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const auto experiment = load_experiment(entry.path());
    const auto checked = check_experiment(experiment);
    EXPECT_FALSE(checked.controller_ids.empty());
    EXPECT_FALSE(experiment.report.empty());
    ++files;
  }
  EXPECT_GE(files, 8);  // 000 x2, 001 x2, 002 x3, 003
}

TEST(ExperimentFile, AValidFileKeepsItsSequenceAndLabels) {
  TempDir dir;
  const auto e = load_experiment(dir.write("e.yaml", ball_experiment()));
  const auto checked = check_experiment(e);
  ASSERT_EQ(e.sequence.size(), 5u);
  EXPECT_EQ(e.sequence[1].kind, SequenceStep::Kind::kStep);
  EXPECT_DOUBLE_EQ(e.sequence[1].offset_m, 5e-4);
  EXPECT_EQ(e.sequence[1].label, "s");
  EXPECT_EQ(checked.rig_name, "ball");
  EXPECT_EQ(checked.controller_ids, (std::vector<std::string>{"servo", "pd"}));
}

TEST(ExperimentFile, ASwitchToAControllerThatIsNotStartedIsRefusedAtItsLine) {
  TempDir dir;
  const auto e = refused(dir, ball_experiment("  - levitate\n"
                                              "  - {do: activate, controller: lqr}\n"
                                              "  - land\n"));
  EXPECT_EQ(e.line, 9);
  EXPECT_EQ(e.key, "sequence[1].controller");
  EXPECT_NE(
      std::string(e.what()).find("'lqr' is not one of the experiment's controllers (servo, pd)"),
      std::string::npos)
      << e.what();
}

TEST(ExperimentFile, AnUnknownRigFileIsRefusedNamingTheKey) {
  TempDir dir;
  auto text = ball_experiment();
  text = std::regex_replace(text, std::regex("rigs/ball.yaml"), "rigs/no_such_rig.yaml");
  const auto e = refused(dir, text);
  EXPECT_EQ(e.key, "rig");
  EXPECT_EQ(e.line, 2);
  EXPECT_NE(std::string(e.what()).find("no_such_rig.yaml"), std::string::npos) << e.what();
}

TEST(ExperimentFile, AStepBeforeLevitationCannotHappen) {
  TempDir dir;
  const auto e = refused(dir, ball_experiment("  - {do: step, offset_m: 5.0e-4}\n"
                                              "  - levitate\n"
                                              "  - land\n"));
  EXPECT_EQ(e.key, "sequence[0]");
  EXPECT_NE(std::string(e.what()).find("a reference step cannot happen here: the rig is ARMED"),
            std::string::npos)
      << e.what();
}

TEST(ExperimentFile, LevitatingTwiceOrLandingALandedObjectCannotHappen) {
  TempDir dir;
  EXPECT_NE(
      std::string(refused(dir, ball_experiment("  - levitate\n  - levitate\n  - land\n")).what())
          .find("levitate cannot happen here: the rig is LEVITATING"),
      std::string::npos);
  EXPECT_NE(std::string(refused(dir, ball_experiment("  - land\n")).what())
                .find("land cannot happen here: the rig is ARMED"),
            std::string::npos);
}

TEST(ExperimentFile, ASequenceMustLandWhatItLevitated) {
  TempDir dir;
  const auto e = refused(dir, ball_experiment("  - levitate\n  - {do: hold, for_s: 1}\n"));
  EXPECT_NE(std::string(e.what()).find("end it with land"), std::string::npos) << e.what();
}

TEST(ExperimentFile, AStepAsLargeAsTheTripBandIsRefused) {
  TempDir dir;
  const auto e = refused(dir, ball_experiment("  - levitate\n"
                                              "  - {do: step, offset_m: 1.0e-3}\n"
                                              "  - land\n"));
  EXPECT_EQ(e.key, "sequence[1].offset_m");
  EXPECT_NE(std::string(e.what()).find("the rig would trip"), std::string::npos) << e.what();
}

TEST(ExperimentFile, UnknownStepsKeysAndLabelsAreRefused) {
  TempDir dir;
  EXPECT_EQ(refused(dir, ball_experiment("  - levitate\n  - {do: jump}\n  - land\n")).key,
            "sequence[1].do");
  EXPECT_EQ(refused(dir, ball_experiment("  - levitate\n  - {do: hold, for_s: 1, fro_s: 2}\n"
                                         "  - land\n"))
                .key,
            "sequence[1].fro_s");
  EXPECT_EQ(
      refused(dir, ball_experiment("", "  - {name: x, step: nowhere, quantity: overshoot_pct}\n"))
          .key,
      "report[0]");
  EXPECT_EQ(
      refused(dir, ball_experiment("", "  - {name: x, step: w, quantity: overshoot_pct}\n")).key,
      "report[0].step");  // 'w' labels a switch, not a step
  EXPECT_EQ(refused(dir, ball_experiment("  - levitate\n  - {do: hold, for_s: 1, label: a}\n"
                                         "  - {do: hold, for_s: 1, label: a}\n  - land\n"))
                .key,
            "sequence[2].label");
}

TEST(ExperimentFile, ASensitivityRowNeedsAnInjectionAndAStartedModelController) {
  TempDir dir;
  const std::string row =
      "  - {name: s, sensitivity: s, quantity: peak_sensitivity, channel: 0, model: servo}\n";
  EXPECT_NE(std::string(refused(dir, ball_experiment("", row)).what())
                .find("needs a scenario with an injection"),
            std::string::npos);
  const auto e = refused(dir, ball_experiment("",
                                              "  - {name: s, sensitivity: s, quantity: "
                                              "peak_sensitivity, channel: 0, model: lqr}\n"));
  EXPECT_EQ(e.key, "report[0].model");
  EXPECT_EQ(
      refused(dir, ball_experiment("",
                                   "  - {name: s, sensitivity: s, quantity: peak_sensitivity, "
                                   "channel: 0, model: servo, paper: 1}\n"))
          .key,
      "report[0].paper");
}

TEST(ExperimentFile, ARotorSpeedScenarioOnARigWithoutARotorIsRefused) {
  TempDir dir;
  auto text = ball_experiment();
  text = std::regex_replace(
      text, std::regex("controllers:\n"),
      "scenario: " + source("experiments/scenarios/amb_speed_step.yaml").string() +
          "\ncontrollers:\n");
  const auto e = refused(dir, text);
  EXPECT_EQ(e.key, "scenario");
  EXPECT_NE(std::string(e.what()).find("changes a rotor's speed; rig 'ball' is a 'ball' model"),
            std::string::npos)
      << e.what();
}

TEST(ExperimentFile, ASupervisorOfAnotherRigIsRefused) {
  TempDir dir;
  auto text = ball_experiment();
  text = std::regex_replace(text, std::regex("supervisor/ball.yaml"), "supervisor/plate1.yaml");
  const auto e = refused(dir, text);
  EXPECT_EQ(e.key, "supervisor");
  EXPECT_NE(std::string(e.what()).find("guards rig 'plate1'"), std::string::npos) << e.what();
}

TEST(ExperimentFile, AControllerForAnotherRigIsRefused) {
  TempDir dir;
  auto text = ball_experiment();
  text = std::regex_replace(text, std::regex("controllers/ball_pd.yaml"),
                            "controllers/plate_pid.yaml");
  const auto e = refused(dir, text);
  EXPECT_EQ(e.key, "controllers");
  EXPECT_NE(std::string(e.what()).find("has 1"), std::string::npos) << e.what();
}

// An H-infinity design below gamma_opt (about 0.059 for this plant) fails (A1)-(A3): the
// experiment stops at its controller file, before any process starts.
TEST(ExperimentFile, ADesignThatFailsItsConditionsIsRefusedBeforeAnythingStarts) {
  TempDir dir;
  std::string dia = config::read_text_file(source("config/controllers/plate_hinf_dia.yaml"));
  dia = std::regex_replace(dia, std::regex("rig: \\.\\./rigs/plate1.yaml"),
                           "rig: " + source("config/rigs/plate1.yaml").string());
  dia = std::regex_replace(dia, std::regex("gamma: 1.0 "), "gamma: 0.01 ");
  const auto controller = dir.write("dia.yaml", dia);
  const std::string text =
      "experiment: {name: t, paper: '001'}\n"
      "rig: " +
      source("config/rigs/plate1.yaml").string() + "\n" +
      "supervisor: " + source("config/supervisor/plate1.yaml").string() + "\n" +
      "controllers:\n  - " + source("config/controllers/plate_pid.yaml").string() + "\n" + "  - " +
      controller.string() + "\n" + "sequence:\n  - levitate\n  - land\n";
  const auto e = refused(dir, text);
  EXPECT_EQ(e.key, "controllers");
  const std::string what = e.what();
  EXPECT_NE(what.find("dia.yaml"), std::string::npos) << what;
  EXPECT_NE(what.find("design.gamma"), std::string::npos) << what;
  EXPECT_NE(what.find("(A"), std::string::npos) << what;
}

}  // namespace
}  // namespace maglev::experiment
