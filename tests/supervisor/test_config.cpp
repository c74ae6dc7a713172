// Supervisor config: the shipped file loads, and every error names file, key and line.
#include <gtest/gtest.h>

#include <filesystem>

#include "supervisor/config.h"
#include "transport/wire_types.h"

namespace maglev::supervisor {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_supervisor_config(text, "sup.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SupervisorConfig, ShippedBallConfigLoads) {
  const auto c =
      load_supervisor_config(std::string(MAGLEV_SOURCE_DIR) + "/config/supervisor/ball.yaml");
  EXPECT_EQ(c.rig, "ball");
  EXPECT_EQ(c.default_controller, "servo");
  EXPECT_FALSE(c.backup_controller.has_value());  // losing the active controller lands the rig
  EXPECT_EQ(c.switch_lead_ticks, 1000u);
  ASSERT_TRUE(c.operating_gap_m.has_value());
  EXPECT_DOUBLE_EQ(*c.operating_gap_m, 1.6e-3);  // paper 000's X
  EXPECT_DOUBLE_EQ(c.step_rate_m_s, 0.0);        // steps are true steps
  EXPECT_DOUBLE_EQ(c.trips.gap_band_m, 0.001);
  ASSERT_TRUE(c.trips.over_current_a.has_value());
  EXPECT_DOUBLE_EQ(*c.trips.over_current_a, 2.8);
  EXPECT_DOUBLE_EQ(c.trips.deadline_miss_rate, 0.01);
  EXPECT_FALSE(c.source_text.empty());
  EXPECT_TRUE(c.record_every_tick);
}

// Every file in config/supervisor/ loads and guards a rig that config/rigs/ has, so a
// moved or renamed file is caught here and not first by a process test.
TEST(SupervisorConfig, EveryShippedConfigLoadsAndNamesAShippedRig) {
  const auto dir = std::filesystem::path(MAGLEV_SOURCE_DIR) / "config/supervisor";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const auto c = load_supervisor_config(entry.path().string());
    EXPECT_EQ(c.rig, entry.path().stem().string());
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(MAGLEV_SOURCE_DIR) / "config/rigs" /
                                        (c.rig + ".yaml")));
    ++files;
  }
  EXPECT_GE(files, 6);  // ball, plate1, plate2, amb_1dof, amb_2dof, flexible_plate
}

TEST(SupervisorConfig, DefaultControllerLongerThanAWireIdIsAnError) {
  const std::string id(msg::MAX_ID_LENGTH + 1, 'c');
  EXPECT_EQ(error_of("default_controller: " + id + "\n"),
            "sup.yaml:1: default_controller: is longer than 31 characters");
  EXPECT_NO_THROW(
      parse_supervisor_config("default_controller: " + id.substr(1) + "\n", "sup.yaml"));
}

TEST(SupervisorConfig, BackupControllerLongerThanAWireIdIsAnError) {
  // Such an id could never match a live controller, so failover would silently never happen.
  const std::string id(msg::MAX_ID_LENGTH + 1, 'b');
  EXPECT_EQ(error_of("default_controller: pd\nbackup_controller: " + id + "\n"),
            "sup.yaml:2: backup_controller: is longer than 31 characters");
  EXPECT_NO_THROW(parse_supervisor_config(
      "default_controller: pd\nbackup_controller: " + id.substr(1) + "\n", "sup.yaml"));
}

TEST(SupervisorConfig, DefaultsApplyToOmittedKeys) {
  const auto c = parse_supervisor_config("default_controller: pd\n", "sup.yaml");
  EXPECT_EQ(c.recordings_dir, "recordings");
  EXPECT_EQ(c.switch_lead_ticks, 20u);
  EXPECT_FALSE(c.backup_controller.has_value());
  EXPECT_FALSE(c.operating_gap_m.has_value());
}

TEST(SupervisorConfig, WrongTypeNamesFileKeyAndLine) {
  const auto e =
      error_of("rig: ball\ndefault_controller: pd\ntrips:\n  gap_band:\n    band_m: wide\n");
  EXPECT_EQ(e, "sup.yaml:5: trips.gap_band.band_m: expected a number, got 'wide'") << e;
}

TEST(SupervisorConfig, OutOfRangeValueNamesFileKeyAndLine) {
  const auto e = error_of("default_controller: pd\n\nreference_rate_m_s: -1\n");
  EXPECT_EQ(e.rfind("sup.yaml:3: reference_rate_m_s: must be >= 0", 0), 0u) << e;
}

TEST(SupervisorConfig, UnknownKeyIsAnError) {
  const auto e = error_of("default_controller: pd\ntrips:\n  over_curent:\n    limit_a: 2\n");
  EXPECT_EQ(e.rfind("sup.yaml:3: trips.over_curent: unknown key", 0), 0u) << e;
}

TEST(SupervisorConfig, MissingDefaultControllerIsAnError) {
  const auto e = error_of("rig: ball\n");
  EXPECT_NE(e.find("sup.yaml:1: default_controller: missing required key"), std::string::npos) << e;
}

TEST(SupervisorConfig, BackupMustDifferFromDefault) {
  const auto e = error_of("default_controller: pd\nbackup_controller: pd\n");
  EXPECT_EQ(e, "sup.yaml:2: backup_controller: must differ from default_controller") << e;
}

TEST(SupervisorConfig, MissRateAboveOneIsAnError) {
  const auto e = error_of("default_controller: pd\ntrips:\n  deadline_miss:\n    max_rate: 3\n");
  EXPECT_EQ(e, "sup.yaml:4: trips.deadline_miss.max_rate: is a fraction of ticks and must be <= 1")
      << e;
}

TEST(SupervisorConfig, SyntaxErrorNamesTheLine) {
  const auto e = error_of("default_controller: pd\ntrips: [1, 2\n");
  EXPECT_EQ(e.rfind("sup.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find("(syntax)"), std::string::npos) << e;
}

TEST(SupervisorConfig, UnreadableFileIsNamed) {
  try {
    load_supervisor_config("/nonexistent/sup.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/sup.yaml"), std::string::npos);
  }
}

TEST(SupervisorConfig, TheRecorderIsTheSupervisorOrAProcessAndNothingElse) {
  const std::string base = "default_controller: servo\n";
  EXPECT_EQ(parse_supervisor_config(base, "sup.yaml").recorder, RecorderPlacement::kSupervisor);
  const auto c =
      parse_supervisor_config(base + "recorder: process\nrecorder_lost_timeout_s: 2\n", "sup.yaml");
  EXPECT_EQ(c.recorder, RecorderPlacement::kProcess);
  EXPECT_DOUBLE_EQ(c.recorder_lost_timeout_s, 2.0);
  const std::string e = error_of(base + "recorder: thread\n");
  EXPECT_NE(e.find("sup.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("recorder"), std::string::npos) << e;
  EXPECT_NE(e.find("'supervisor' or 'process'"), std::string::npos) << e;
  EXPECT_NE(error_of(base + "recorder_lost_timeout_s: 0\n").find("recorder_lost_timeout_s"),
            std::string::npos);
}

}  // namespace
}  // namespace maglev::supervisor
