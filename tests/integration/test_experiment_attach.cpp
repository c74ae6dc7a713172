// maglev-experiment with `attach: true`: a rig that already runs (started here as a lab would
// start it) is driven through paper 000's sequence and reported on from the file its
// supervisor records, and nothing of it is started or stopped by the runner.
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "loop_fixture.h"

namespace maglev::testing {
namespace {

namespace fs = std::filesystem;

class ExperimentAttach : public LoopTest {};

TEST_F(ExperimentAttach, DrivesARunningRigThroughTheSequenceAndLeavesItRunning) {
  start_supervisor();
  ASSERT_TRUE(wait_until([&] { return observer_->state().heartbeat() > 0; }, 20));
  start_plant();
  start_controller("servo", "config/controllers/ball_servo.yaml");
  start_controller("pd", "config/controllers/ball_pd.yaml");

  std::ifstream in(source_file("experiments/000_ball.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml =
      std::regex_replace(text.str(), std::regex("\nmode: lockstep\n"), "\nattach: true\n");
  yaml = std::regex_replace(yaml, std::regex("\\.\\./config/"), source_file("config") + "/");
  const fs::path file = work_dir_ / "attach.yaml";
  std::ofstream(file) << yaml;
  const fs::path out = work_dir_ / "experiment";
  // From the rig's directory: its supervisor names its recording relative to it.
  const CommandResult r = run_command({binary("maglev-experiment"), "run", file.string(), "--out",
                                       out.string(), "--domain", std::to_string(domain_)},
                                      work_dir_.string(), 240);
  ASSERT_EQ(r.exit_code, 0) << r.output << logs();
  EXPECT_EQ(r.output.find("started "), std::string::npos) << r.output;  // it started nothing
  EXPECT_FALSE(fs::exists(out / "logs"));
  std::ifstream report_in(out / "report.json");
  const auto report = nlohmann::json::parse(report_in);
  EXPECT_TRUE(report["passed"]);
  EXPECT_EQ(report["missing_samples"], 0);
  for (const auto& row : report["rows"]) {
    if (row["name"] != "servo step settling time (2 %)") continue;
    EXPECT_GT(row["ours"].get<double>(), 0.09);
    EXPECT_LT(row["ours"].get<double>(), 0.13);
  }
  // The rig is the lab's: still running, landed (IDLE: the next experiment arms it again).
  for (const char* name : {"supervisor", "plant_server", "servo", "pd"})
    EXPECT_TRUE(processes_.at(name)->running()) << name;
  EXPECT_EQ(observer_->state().state(), transport::wire::SUPERVISOR_STATE_IDLE);
}

}  // namespace
}  // namespace maglev::testing
