// A controller plugin on the real rig: controller_node loads a law from a shared library built
// outside the host (tests/plugins), the supervisor switches to it live and back; a plugin law
// that throws while it drives the ball is put in FAULT by its host, and the supervisor trips on
// that status and fails over to the backup at the next tick; a bad library (crashing factory,
// other ABI, no entry point, ...) never reaches the rig. All in lockstep.
#include <fstream>
#include <regex>

#include "loop_fixture.h"

namespace maglev::testing {
namespace {

namespace wire = transport::wire;

class PluginLoop : public LoopTest {
 protected:
  /// A plugin controller file in the test's directory; `fault` is the design's fault block.
  std::string plugin_file(const std::string& id, const std::string& fault = "") {
    const auto path = work_dir_ / (id + ".yaml");
    std::ofstream(path) << "id: " << id << "\ntype: plugin\nlibrary: " << MAGLEV_TEST_PLUGIN_DIR
                        << "/maglev_controller_test_pd.so\nrig: "
                        << source_file("config/rigs/ball.yaml")
                        << "\nsample_period_s: 1.0e-4\n"
                           "limits: {voltage_min_v: -30, voltage_max_v: 30}\n"
                           "design:\n"
                           "  kp_a_per_m: 738.6\n"
                           "  kd_a_s_per_m: 4.758\n"
                           "  derivative_filter_s: 3.333e-4\n"
                           "  current_loop_bandwidth_rad_s: 1500\n"
                        << (fault.empty() ? "" : "  fault: " + fault + "\n");
    return path.string();
  }
  /// `ctl activate id`, retried while the new node's shadow is not yet accepted; then the first
  /// tick driven by it.
  std::uint64_t activate(const std::string& id) {
    const std::uint64_t after = observer_->last_seq();
    std::string answer;
    EXPECT_TRUE(activate_when_accepted(id, 30, &answer)) << answer << logs();
    const std::uint32_t key = transport::controller_key(id);
    std::uint64_t first = 0;
    EXPECT_TRUE(wait_until(
        [&] {
          for (const auto& t : observer_->ticks()) {
            if (t.seq > after && t.active_key == key) {
              first = t.seq;
              return true;
            }
          }
          return false;
        },
        20));
    return first;
  }
};

TEST_F(PluginLoop, SwitchesLiveToAPluginLawAndBack) {
  const std::uint64_t settled = levitate_and_settle();
  ASSERT_GT(settled, 0u);
  start_controller("plugged", plugin_file("plugged"));
  const std::uint64_t first = activate("plugged");
  ASSERT_GT(first, 0u);
  ASSERT_TRUE(wait_for_seq(first + 5000));
  // A 0.1 mm step under the plugin law, then back to the servo.
  ASSERT_EQ(ctl({"step", "1.0e-4"}).exit_code, 0);
  const std::uint64_t stepped = observer_->last_seq();
  ASSERT_TRUE(wait_for_seq(stepped + 5000));
  const std::uint64_t back = activate("servo");
  ASSERT_GT(back, first);
  ASSERT_TRUE(wait_for_seq(back + 2000));

  const auto ticks = observer_->ticks();
  const std::uint32_t plugged = transport::controller_key("plugged");
  // The step's first tick, from the plant's own reference (the observer may lag the request).
  std::uint64_t step_tick = back;
  for (std::uint64_t k = first; k < back; ++k) {
    if (const auto* t = find(ticks, k); t != nullptr && t->reference_m > 1.65e-3) {
      step_tick = k;
      break;
    }
  }
  ASSERT_LT(step_tick, back) << "the step never reached the plant";
  double worst_hold_m = 0.0;
  for (std::uint64_t k = first - 100; k < back + 2000; ++k) {
    const auto* t = find(ticks, k);
    ASSERT_NE(t, nullptr) << "skipped tick " << k;
    ASSERT_FALSE(t->flags & wire::SAMPLE_FLAG_HOLDING) << "deadline miss at " << k;
    ASSERT_EQ(t->plant_mode, wire::PLANT_MODE_LEVITATE);
    if (k >= first && k < back) {
      ASSERT_EQ(t->active_key, plugged) << "tick " << k;
    }
    if (k >= first && k < step_tick) worst_hold_m = std::max(worst_hold_m, t->worst_error_m);
  }
  EXPECT_LT(worst_hold_m, 20e-6) << "the plugin law holding the ball after the switch";
  // Settled on the stepped reference with no static error (the law's feedforward is exact).
  const auto* before_back = find(ticks, back - 1);
  EXPECT_LT(std::abs(before_back->gap_m - before_back->reference_m), 1e-6);
  EXPECT_EQ(observer_->state().latched_trips().size(), 0u) << describe_trips();
  land_on_request();
}

TEST_F(PluginLoop, APluginThatThrowsWhileActiveFaultsAndTheBackupTakesOver) {
  // The lab's supervisor config with a backup: the PD.
  {
    std::ifstream in(source_file("config/supervisor/ball.yaml"));
    std::ofstream out(work_dir_ / "supervisor.yaml");
    out << in.rdbuf() << "\nbackup_controller: pd\n";
  }
  supervisor_config_ = (work_dir_ / "supervisor.yaml").string();
  const std::uint64_t settled = levitate_and_settle();
  ASSERT_GT(settled, 0u);
  // It throws once the reference is above 1.65 mm, i.e. at the operator's step.
  Process& faulty = start_controller("faulty", plugin_file("faulty",
                                                           "{kind: throw, after_steps: 0, "
                                                           "above_reference_m: 1.65e-3}"));
  const std::uint64_t first = activate("faulty");
  ASSERT_GT(first, 0u);
  ASSERT_TRUE(wait_for_seq(first + 2000));
  ASSERT_EQ(ctl({"step", "1.0e-4"}).exit_code, 0);
  // The host puts the law in FAULT and says why, once; the process stays (alive and silent).
  ASSERT_TRUE(wait_until(
      [&] {
        return faulty.log().find("FAULT: the law threw (test_pd: deliberate fault") !=
               std::string::npos;
      },
      20))
      << faulty.log();
  // The supervisor acts on that status: a trip naming the controller, and the backup flies on.
  ASSERT_TRUE(wait_for_trip(wire::TRIP_CONTROLLER_LOST, "faulty", 20)) << describe_trips();
  const std::uint32_t backup = transport::controller_key("pd");
  std::uint64_t back = 0;
  ASSERT_TRUE(wait_until(
      [&] {
        const auto ticks = observer_->ticks();
        for (auto it = ticks.rbegin(); it != ticks.rend() && it->seq > first; ++it) {
          if (it->active_key != backup) break;
          back = it->seq;
        }
        return back > 0;
      },
      60))
      << describe_trips() << logs();
  ASSERT_TRUE(wait_for_seq(back + 10000));
  const auto ticks = observer_->ticks();
  const auto* later = find(ticks, back + 10000);
  ASSERT_NE(later, nullptr);
  std::cout << describe_trips() << "\nback on the PD at seq " << back << "; 1 s later mode "
            << later->plant_mode << ", gap error " << later->worst_error_m * 1e6 << " um\n";
  EXPECT_EQ(later->active_key, backup);
  EXPECT_EQ(later->plant_mode, wire::PLANT_MODE_LEVITATE);
  EXPECT_LT(later->worst_error_m, 20e-6);
  EXPECT_EQ(observer_->state().state(), wire::SUPERVISOR_STATE_LEVITATING);
  EXPECT_TRUE(faulty.running());
  land_on_request();
}

TEST_F(PluginLoop, ABadPluginNeverReachesTheRig) {
  // Each bad library stops controller_node with one clear line and exit 2 before it creates a
  // participant: the supervisor never hears of it.
  start_supervisor();
  ASSERT_TRUE(wait_until([&] { return observer_->state().heartbeat() > 0; }, 20));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"factory_crashes", "crashed the process with SIGSEGV"},
      {"other_abi",
       "built for controller plugin ABI version 2 (SDK 9.9.9), this controller_node "
       "speaks version 1"},
      {"not_a_plugin", "does not export maglev_controller_plugin"},
      {"factory_throws", "the plugin's factory threw"},
      {"missing", "no such plugin library"},
  };
  for (const auto& [library, expected] : cases) {
    const std::string id = "bad_" + library;
    const auto path = work_dir_ / (id + ".yaml");
    std::ofstream(path) << "id: " << id << "\ntype: plugin\nlibrary: " << MAGLEV_TEST_PLUGIN_DIR
                        << "/maglev_controller_" << library
                        << ".so\nrig: " << source_file("config/rigs/ball.yaml")
                        << "\nsample_period_s: 1.0e-4\n"
                           "limits: {voltage_min_v: -30, voltage_max_v: 30}\ndesign: {}\n";
    Process& node = start_controller(id, path.string());
    EXPECT_EQ(node.wait(30), 2) << node.log();
    EXPECT_NE(node.log().find(expected), std::string::npos) << node.log();
    EXPECT_NE(node.log().find(id + ".yaml"), std::string::npos) << node.log();
    EXPECT_EQ(node.log().find("on rig/"), std::string::npos)
        << "it announced itself: " << node.log();
  }
  const CommandResult status = ctl({"status"});
  EXPECT_EQ(status.output.find("bad_"), std::string::npos) << status.output;
}

}  // namespace
}  // namespace maglev::testing
