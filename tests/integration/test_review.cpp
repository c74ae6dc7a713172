// maglev-review on real recordings (issue "recordings"): three lockstep runs of the ball on one
// plant, each under its own supervisor and so its own file — levitate, switch to a PD, step the
// reference by +0.5 mm, and 0.8 s of plant time after. The first two use the same PD: compare
// must say they agree (exit 0). The third uses a PD whose Kp is 30 % higher: compare must fail
// (exit 1) naming the gap trace and a step metric. list must show the three runs with their step
// and switch, and bad input must end in one line and exit 2.
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "loop_fixture.h"

namespace maglev::testing {
namespace {

namespace wire = transport::wire;
namespace fs = std::filesystem;

constexpr std::uint64_t kSettleTicks = 5000;
constexpr std::uint64_t kAfterStepTicks = 8000;

class Review : public LoopTest {
 protected:
  /// A copy of the PD's YAML with id `id` and Kp scaled by `kp_scale`.
  std::string pd_yaml(const std::string& id, double kp_scale) {
    std::ifstream in(source_file("config/controllers/ball_pd.yaml"));
    std::stringstream yaml;
    yaml << in.rdbuf();
    std::string text = std::regex_replace(yaml.str(), std::regex("\nid: pd "), "\nid: " + id + " ");
    text = std::regex_replace(text, std::regex("\nrig: \\.\\./rigs/ball\\.yaml"),
                              "\nrig: " + source_file("config/rigs/ball.yaml"));
    std::ostringstream kp;
    kp << "kp_a_per_m: " << 738.6 * kp_scale;
    text = std::regex_replace(text, std::regex("kp_a_per_m: 738\\.6"), kp.str());
    const fs::path path = work_dir_ / (id + ".yaml");
    std::ofstream(path) << text;
    return path.string();
  }
  /// The first tick after `seq` in `mode`, waiting for it.
  std::uint64_t wait_for_mode_after(std::uint64_t seq, std::uint32_t mode, double timeout_s) {
    std::uint64_t found = 0;
    wait_until(
        [&] {
          for (const auto& t : observer_->ticks()) {
            if (t.seq > seq && t.plant_mode == mode) {
              found = t.seq;
              return true;
            }
          }
          return false;
        },
        timeout_s);
    return found;
  }
  /// One run under a supervisor of its own; returns its recording, moved to runs/NAME.mcap.
  fs::path run(const std::string& name, const std::string& controller, bool first,
               const std::string& note = {}) {
    if (!first) start_supervisor();
    arm();
    if (!note.empty()) {
      const CommandResult noted = ctl({"note", note, "--tag", "hot"});
      EXPECT_EQ(noted.exit_code, 0) << noted.output;
      EXPECT_NE(noted.output.find("noted: " + note + " #hot"), std::string::npos) << noted.output;
    }
    const std::uint64_t from = observer_->last_seq();
    EXPECT_EQ(ctl({"levitate"}).exit_code, 0);
    const std::uint64_t lev = wait_for_mode_after(from, wire::PLANT_MODE_LEVITATE, 30);
    EXPECT_NE(lev, 0u) << "run " << name << " never levitated";
    EXPECT_TRUE(wait_for_seq(lev + kSettleTicks));
    const CommandResult activated = ctl({"activate", controller});
    EXPECT_EQ(activated.exit_code, 0) << activated.output;
    const std::uint32_t key = transport::controller_key(controller);
    EXPECT_TRUE(wait_until(
        [&] {
          const auto ticks = observer_->ticks();
          return !ticks.empty() && ticks.back().active_key == key;
        },
        30));
    EXPECT_TRUE(wait_for_seq(observer_->last_seq() + 3000));
    EXPECT_EQ(ctl({"step", "0.0005"}).exit_code, 0);
    EXPECT_TRUE(wait_for_seq(observer_->last_seq() + kAfterStepTicks));
    const fs::path recorded = stop_and_get_recording();
    const fs::path kept = work_dir_ / "runs" / (name + ".mcap");
    fs::create_directories(kept.parent_path());
    fs::rename(recorded, kept);
    return kept;
  }
  CommandResult review(std::vector<std::string> args) {
    args.insert(args.begin(), binary("maglev-review"));
    return run_command(args, work_dir_.string(), 120);
  }
};

TEST_F(Review, TwoRunsOfOneControllerAgreeAndAChangedGainIsCaughtByName) {
  supervisor_extra_args_ = {"--operator", "alice", "--tag", "gain-study", "--tag", "ball"};
  start_supervisor();
  ASSERT_TRUE(wait_until([&] { return observer_->state().heartbeat() > 0; }, 20));
  start_plant();
  start_controller("servo", "config/controllers/ball_servo.yaml");
  start_controller("pd", "config/controllers/ball_pd.yaml");
  start_controller("pdhot", pd_yaml("pdhot", 1.3));
  const fs::path a = run("a", "pd", true);
  ASSERT_FALSE(HasFatalFailure());
  const fs::path b = run("b", "pd", false);
  ASSERT_FALSE(HasFatalFailure());
  const fs::path c = run("c", "pdhot", false, "Kp +30 %");
  ASSERT_FALSE(HasFatalFailure());

  const CommandResult same = review({"compare", a.string(), b.string(), "--window", "0.7", "--plot",
                                     (work_dir_ / "ab.svg").string()});
  std::cout << same.output;
  EXPECT_EQ(same.exit_code, 0) << same.output;
  EXPECT_NE(same.output.find("runs agree within tolerances"), std::string::npos);
  std::ifstream svg(work_dir_ / "ab.svg");
  std::stringstream svg_text;
  svg_text << svg.rdbuf();
  EXPECT_NE(svg_text.str().find("<polyline"), std::string::npos) << "no traces in the overlay";
  EXPECT_NE(svg_text.str().find(">step</text>"), std::string::npos) << "no step marked";

  const CommandResult changed = review({"compare", a.string(), c.string(), "--window", "0.7"});
  std::cout << changed.output;
  EXPECT_EQ(changed.exit_code, 1) << changed.output;
  EXPECT_NE(changed.output.find("FAIL gap_m_0"), std::string::npos) << changed.output;
  EXPECT_TRUE(changed.output.find("FAIL settling_time_s") != std::string::npos ||
              changed.output.find("FAIL overshoot_fraction") != std::string::npos ||
              changed.output.find("FAIL rise_time_s") != std::string::npos)
      << "no step metric named:\n"
      << changed.output;
  EXPECT_NE(changed.output.find("metadata active controller.id: pd -> pdhot"), std::string::npos)
      << changed.output;
  EXPECT_NE(changed.output.find("metadata active controller.yaml: <"), std::string::npos)
      << "the active controllers' YAMLs are not told apart:\n"
      << changed.output;
  EXPECT_NE(same.output.find("metadata: the same"), std::string::npos) << same.output;
  EXPECT_TRUE(std::regex_search(changed.output, std::regex("\ncontrollers +pd +pdhot\n")))
      << "the controllers in use are not side by side:\n"
      << changed.output;

  const CommandResult json =
      review({"compare", a.string(), c.string(), "--window", "0.7", "--json"});
  EXPECT_EQ(json.exit_code, 1);
  EXPECT_NE(json.output.find("\"agree\": false"), std::string::npos) << json.output;

  const CommandResult list = review({"list", (work_dir_ / "runs").string()});
  std::cout << list.output;
  ASSERT_EQ(list.exit_code, 0) << list.output;
  for (const char* f : {"a.mcap", "b.mcap", "c.mcap"}) {
    EXPECT_NE(list.output.find(f), std::string::npos) << f << " not listed:\n" << list.output;
  }
  const CommandResult list_json = review({"list", (work_dir_ / "runs").string(), "--json"});
  ASSERT_EQ(list_json.exit_code, 0);
  EXPECT_NE(list_json.output.find("\"steps\": 1"), std::string::npos) << list_json.output;
  EXPECT_NE(list_json.output.find("\"switches\": 1"), std::string::npos) << list_json.output;
  EXPECT_NE(list_json.output.find("\"lost_samples\": 0"), std::string::npos) << list_json.output;
  EXPECT_NE(list_json.output.find("\"operator\": \"alice\""), std::string::npos)
      << list_json.output;
  EXPECT_NE(list.output.find("c.mcap: note "), std::string::npos) << list.output;
  EXPECT_NE(list.output.find("Kp +30 % #hot"), std::string::npos) << list.output;
  const CommandResult summary = review({"summary", c.string()});
  EXPECT_NE(summary.output.find("experiment  operator alice, tags gain-study,ball"),
            std::string::npos)
      << summary.output;
  EXPECT_NE(summary.output.find("+git."), std::string::npos) << "no git description recorded";

  // Bad input: one line, exit 2, nothing written.
  const fs::path text = work_dir_ / "notes.mcap";
  std::ofstream(text) << "not a recording\n";
  const fs::path plot = work_dir_ / "never.svg";
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"compare", a.string(), text.string(), "--plot", plot.string()},
           {"plot", text.string(), "-o", plot.string()},
           {"summary", (work_dir_ / "absent.mcap").string()},
           {"compare", a.string(), b.string(), "--align", "trip"},
           {"compare", a.string(), b.string(), "--tol", "speed=1"}}) {
    const CommandResult r = review(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << " " << args[2] << ": " << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(plot));
  }
}

}  // namespace
}  // namespace maglev::testing
