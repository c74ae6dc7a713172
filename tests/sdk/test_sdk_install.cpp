// The SDK as a lab machine gets it: `cmake --install` of this build into a scratch prefix, the
// out-of-tree example (examples/my_controller) configured and built against that prefix alone,
// its plugin installed there, and then only the INSTALLED programs and configs in lockstep:
// supervisor, plant_server, controller_node with the built-in PD and controller_node with the
// plugin. The ball levitates under the PD, steps, switches live to the lead-lag, steps again and
// switches back; the figures of both laws from the same run are printed side by side.
#include <signal.h>
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>

#include "system_fixture.h"
#include "transport/topics.h"

namespace maglev::testing {
namespace {

namespace fs = std::filesystem;
namespace wire = transport::wire;

/// This build installed into a scratch prefix, with the example built against it; removed at
/// exit (the install is a copy of every program) unless MAGLEV_KEEP_SDK_SCRATCH is set.
struct InstalledSdk {
  fs::path scratch, prefix, example_build;
  std::string failure;  ///< what went wrong, with the command's output; empty if nothing

  InstalledSdk() = default;
  InstalledSdk(const InstalledSdk&) = delete;
  InstalledSdk& operator=(const InstalledSdk&) = delete;
  ~InstalledSdk() {
    if (!scratch.empty() && std::getenv("MAGLEV_KEEP_SDK_SCRATCH") == nullptr) {
      std::error_code ignored;
      fs::remove_all(scratch, ignored);
    }
  }

  fs::path bin(const std::string& name) const { return prefix / "bin" / name; }
  fs::path share(const std::string& relative) const {
    return prefix / "share" / "maglev_hil" / relative;
  }
};

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

void install_sdk(InstalledSdk& s) {
  char dir[] = "/tmp/maglev-sdk-XXXXXX";
  if (mkdtemp(dir) == nullptr) {
    s.failure = "mkdtemp failed";
    return;
  }
  s.scratch = dir;
  s.prefix = s.scratch / "prefix";
  s.example_build = s.scratch / "example-build";
  const std::string cmake = MAGLEV_CMAKE_COMMAND;
  auto run = [&](const std::string& what, const std::vector<std::string>& argv, double timeout_s) {
    if (!s.failure.empty()) return;
    const CommandResult r = run_command(argv, s.scratch.string(), timeout_s);
    if (r.exit_code != 0) {
      s.failure = what + " (exit " + std::to_string(r.exit_code) + "):\n" + r.output;
    }
  };
  run("cmake --install", {cmake, "--install", MAGLEV_BUILD_DIR, "--prefix", s.prefix.string()},
      120);
  // Only the scratch prefix: no package registry, no system maglev_hil; the build's compiler,
  // and -Werror on the example as on this repository's own code.
  run("configure the example",
      {cmake, "-S", source_file("examples/my_controller"), "-B", s.example_build.string(),
       "-DCMAKE_PREFIX_PATH=" + s.prefix.string(), "-DCMAKE_INSTALL_PREFIX=" + s.prefix.string(),
       "-DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF", "-DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF",
       "-DCMAKE_CXX_COMPILER=" MAGLEV_CXX_COMPILER, "-DCMAKE_CXX_FLAGS=-Werror"},
      120);
  run("build the example", {cmake, "--build", s.example_build.string()}, 300);
  run("install the plugin", {cmake, "--install", s.example_build.string()}, 60);
}

/// Step figures of one reference step in the observer's ticks from `from` (the first tick at
/// the new reference) over `ticks` ticks; 2 % band of the step, as tools/review does.
struct StepFigures {
  double settling_s = NAN, overshoot = NAN, steady_error_m = NAN;
};
StepFigures step_figures(const std::vector<Observer::Tick>& all, std::uint64_t from,
                         std::uint64_t ticks, double initial_m, double target_m, double ts) {
  StepFigures f;
  const double step_m = target_m - initial_m;
  double last_outside = 0.0, peak = 0.0, error_sum = 0.0;
  std::uint64_t counted = 0, tail = 0;
  for (const auto& t : all) {
    if (t.seq < from || t.seq >= from + ticks) continue;
    ++counted;
    const double since_s = static_cast<double>(t.seq - from) * ts;
    if (std::abs(t.gap_m - target_m) > 0.02 * std::abs(step_m)) last_outside = since_s;
    peak = std::max(peak, (t.gap_m - target_m) / step_m);
    if (t.seq >= from + ticks - static_cast<std::uint64_t>(0.1 / ts)) {
      error_sum += t.gap_m - target_m;
      ++tail;
    }
  }
  if (counted != ticks || tail == 0) return f;
  f.settling_s = last_outside;
  f.overshoot = peak;
  f.steady_error_m = error_sum / static_cast<double>(tail);
  return f;
}

/// Compute-time windows a controller reported (ControllerStatus, ~10 Hz).
struct ComputeFigures {
  double p50_us = NAN, p99_us = NAN, worst_p99_us = NAN;
  std::size_t windows = 0;
};

class SdkInstall : public SystemTest {
 protected:
  void SetUp() override {
    // What the installed programs find by themselves: no plugin path, no profiles directory.
    unsetenv("MAGLEV_PLUGIN_PATH");
    unsetenv("MAGLEV_PROFILES_DIR");
    SystemTest::SetUp();
  }

  Process& start(const std::string& name, const std::vector<std::string>& argv) {
    auto p = std::make_unique<Process>(name, argv, work_dir_.string(),
                                       (work_dir_ / (name + ".log")).string());
    Process& ref = *p;
    processes_[name] = std::move(p);
    return ref;
  }
  CommandResult installed_ctl(const InstalledSdk& sdk, const std::vector<std::string>& args,
                              double timeout_s = 40) {
    std::vector<std::string> argv{sdk.bin("supervisor").string(), "ctl", "--rig", "ball"};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_command(argv, work_dir_.string(), timeout_s);
  }
  void watch_status() {
    status_reader_ = std::make_unique<transport::Reader<wire::ControllerStatusPubSubType>>(
        *participant_, transport::topics::kControllerStatus, transport::QosRole::kStatus,
        [this](const wire::ControllerStatus& s, const auto&) {
          std::lock_guard lock(status_mutex_);
          statuses_[s.controller_id().to_string()].push_back(s);
        });
  }
  ComputeFigures compute_figures(const std::string& id) {
    std::lock_guard lock(status_mutex_);
    ComputeFigures f;
    std::vector<double> p50, p99;
    for (const auto& s : statuses_[id]) {
      if (s.compute_p99_ns() <= 0.0) continue;  // no window handed over yet
      p50.push_back(s.compute_p50_ns() / 1e3);
      p99.push_back(s.compute_p99_ns() / 1e3);
    }
    f.windows = p50.size();
    if (p50.empty()) return f;
    auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    f.p50_us = median(p50);
    f.p99_us = median(p99);
    f.worst_p99_us = *std::max_element(p99.begin(), p99.end());
    return f;
  }
  /// The controller's count of samples it never saw (ControllerStatus.samples_skipped) as of a
  /// status that answered `seq` or later; waits for one (bounded). -1 if none came.
  long long skipped_as_of(const std::string& id, std::uint64_t seq) {
    long long skipped = -1;
    wait_until(
        [&] {
          std::lock_guard lock(status_mutex_);
          for (const auto& s : statuses_[id]) {
            if (s.last_sample_seq() >= seq) {
              skipped = static_cast<long long>(s.samples_skipped());
              return true;
            }
          }
          return false;
        },
        10);
    return skipped;
  }
  bool wait_for_seq(std::uint64_t seq, double timeout_s = 60) {
    return wait_until([&] { return observer_->last_seq() >= seq; }, timeout_s);
  }
  /// The first tick after `after` whose reference differs from `old_reference_m`.
  std::uint64_t wait_for_reference_change(std::uint64_t after, double old_reference_m) {
    std::uint64_t seq = 0;
    wait_until(
        [&] {
          for (const auto& t : observer_->ticks()) {
            if (t.seq > after && std::abs(t.reference_m - old_reference_m) > 1e-9) {
              seq = t.seq;
              return true;
            }
          }
          return false;
        },
        30);
    return seq;
  }
  /// The first tick after `after` that `key` drives.
  std::uint64_t wait_for_active(std::uint64_t after, std::uint32_t key) {
    std::uint64_t seq = 0;
    wait_until(
        [&] {
          for (const auto& t : observer_->ticks()) {
            if (t.seq > after && t.active_key == key) {
              seq = t.seq;
              return true;
            }
          }
          return false;
        },
        30);
    return seq;
  }

  std::mutex status_mutex_;
  std::map<std::string, std::vector<wire::ControllerStatus>> statuses_;
  std::unique_ptr<transport::Reader<wire::ControllerStatusPubSubType>> status_reader_;
};

const Observer::Tick* find_tick(const std::vector<Observer::Tick>& ticks, std::uint64_t seq) {
  const auto it =
      std::lower_bound(ticks.begin(), ticks.end(), seq,
                       [](const Observer::Tick& t, std::uint64_t s) { return t.seq < s; });
  return it != ticks.end() && it->seq == seq ? &*it : nullptr;
}

/// What the install put where (cmake/README.md), and that the example used nothing else.
void expect_sdk_layout(const InstalledSdk& sdk, const fs::path& work_dir) {
  for (const char* program :
       {"controller_node", "plant_server", "supervisor", "maglev-recorder", "maglev-gateway",
        "maglev-design", "maglev-experiment", "maglev-review", "maglev-mcap-info",
        "maglev-rig-emulator", "maglev-raw-dds-controller"}) {
    EXPECT_TRUE(fs::is_regular_file(sdk.bin(program))) << program;
  }
  for (const char* file : {"include/maglev_hil/core/controller.h",
                           "include/maglev_hil/core/signals.h",
                           "include/maglev_hil/core/linear_model.h",
                           "include/maglev_hil/core/design/c2d.h",
                           "include/maglev_hil/core/design/sampled_loop.h",
                           "include/maglev_hil/core/ball/ball_plant.h",
                           "include/maglev_hil/config/controller_plugin.h",
                           "lib/libmaglev_core.a",
                           "lib/libmaglev_design.a",
                           "lib/cmake/maglev_hil/maglev_hilConfig.cmake",
                           "lib/cmake/maglev_hil/maglev_hilConfigVersion.cmake",
                           "lib/cmake/maglev_hil/maglev_hilTargets.cmake",
                           "lib/cmake/maglev_hil/MaglevControllerPlugin.cmake",
                           "share/maglev_hil/profiles/qos.xml",
                           "share/maglev_hil/profiles/local.xml",
                           "share/maglev_hil/config/rigs/ball.yaml",
                           "share/maglev_hil/config/controllers/ball_pd.yaml",
                           "share/maglev_hil/config/supervisor/ball.yaml",
                           "share/maglev_hil/examples/my_controller/lead_lag.yaml",
                           "lib/maglev_hil/plugins/maglev_controller_lead_lag.so"}) {
    EXPECT_TRUE(fs::is_regular_file(sdk.prefix / file)) << file;
  }
  // No test or benchmark is installed.
  for (const auto& entry : fs::directory_iterator(sdk.prefix / "bin")) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name.rfind("test_", 0) != 0 && name.find("bench") == std::string::npos) << name;
  }
  // The example found this prefix's package, not another.
  const std::string cache = read_file(sdk.example_build / "CMakeCache.txt");
  EXPECT_NE(cache.find("maglev_hil_DIR:PATH=" + (sdk.prefix / "lib/cmake/maglev_hil").string()),
            std::string::npos);
  // Its build's controller file names the installed rig (so a copied example loads anywhere).
  EXPECT_NE(read_file(sdk.example_build / "lead_lag.yaml")
                .find("rig: " + sdk.share("config/rigs/ball.yaml").string()),
            std::string::npos);
  // The plugin exports its entry point and nothing else (its version script).
  const CommandResult nm =
      run_command({"/usr/bin/nm", "-D", "--defined-only",
                   (sdk.prefix / "lib/maglev_hil/plugins/maglev_controller_lead_lag.so").string()},
                  work_dir.string(), 30);
  ASSERT_EQ(nm.exit_code, 0) << nm.output;
  std::set<std::string> exported;
  std::istringstream lines(nm.output);
  for (std::string line; std::getline(lines, line);) {
    const auto space = line.find_last_of(' ');
    if (space != std::string::npos) exported.insert(line.substr(space + 1));
  }
  EXPECT_EQ(exported, std::set<std::string>{"maglev_controller_plugin"}) << nm.output;
}

TEST_F(SdkInstall, TheExampleBuildsAgainstTheInstalledSdkAndItsProgramsSwitchToItAndBack) {
  InstalledSdk sdk;
  install_sdk(sdk);
  ASSERT_TRUE(sdk.failure.empty()) << sdk.failure;
  expect_sdk_layout(sdk, work_dir_);
  if (HasFatalFailure()) return;
  const double ts = 1e-4, gap_m = 1.6e-3, step_m = 5e-4;
  const std::uint32_t pd_key = transport::controller_key("pd");
  const std::uint32_t lead_lag_key = transport::controller_key("lead_lag");

  // The installed supervisor config, with the PD as the controller ARM makes active.
  std::string supervisor = read_file(sdk.share("config/supervisor/ball.yaml"));
  const std::regex default_controller("default_controller: *servo");
  ASSERT_TRUE(std::regex_search(supervisor, default_controller));
  supervisor = std::regex_replace(supervisor, default_controller, "default_controller: pd");
  const fs::path supervisor_yaml = work_dir_ / "supervisor.yaml";
  std::ofstream(supervisor_yaml) << supervisor;

  watch_status();
  start("supervisor",
        {sdk.bin("supervisor").string(), "run", "--config", supervisor_yaml.string()});
  ASSERT_TRUE(wait_until([&] { return observer_->state().heartbeat() > 0; }, 20))
      << "no supervisor heartbeat";
  start("plant_server",
        {sdk.bin("plant_server").string(), "--rig", sdk.share("config/rigs/ball.yaml").string(),
         "--mode", "lockstep", "--lockstep-timeout", "0.5"});
  ASSERT_TRUE(wait_until([&] { return observer_->state().last_plant_seq() > 0; }, 30))
      << "the supervisor never heard from the plant";
  observer_->watch_plant(*participant_);
  start("pd", {sdk.bin("controller_node").string(), "--config",
               sdk.share("config/controllers/ball_pd.yaml").string()});
  // The plugin's file, found in <prefix>/lib/maglev_hil/plugins next to the node's bin/.
  start("lead_lag", {sdk.bin("controller_node").string(), "--config",
                     sdk.share("examples/my_controller/lead_lag.yaml").string()});
  // Both answering (the supervisor knows them) before ARM, which makes the PD active.
  ASSERT_TRUE(wait_until(
      [&] {
        std::lock_guard lock(status_mutex_);
        return !statuses_["pd"].empty() && !statuses_["lead_lag"].empty();
      },
      30))
      << "a controller_node never reported its status";
  CommandResult r;
  ASSERT_TRUE(wait_until(
      [&] {
        r = installed_ctl(sdk, {"arm"});
        return r.exit_code == 0 || observer_->state().state() == wire::SUPERVISOR_STATE_ARMED;
      },
      30))
      << "arm never accepted: " << r.output;
  r = installed_ctl(sdk, {"levitate"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::uint64_t lev = wait_for_levitation(60);
  ASSERT_GT(lev, 0u);
  // A node joining a running plant misses the samples before it is heard; from ARM on the
  // lockstep plant waits for both, so the counts must not grow after this.
  const long long pd_skipped_before = skipped_as_of("pd", lev);
  const long long lead_lag_skipped_before = skipped_as_of("lead_lag", lev);
  ASSERT_GE(pd_skipped_before, 0);
  ASSERT_GE(lead_lag_skipped_before, 0);
  // The ramp from 3.0 to 1.6 mm at 4 mm/s (3500 ticks), then settling.
  ASSERT_TRUE(wait_for_seq(lev + 6000));

  // A reference step of +0.5 mm and back under `active`; returns the step's figures.
  auto step_and_back = [&](const char* name) {
    std::uint64_t before = observer_->last_seq();
    CommandResult step = installed_ctl(sdk, {"step", std::to_string(step_m)});
    EXPECT_EQ(step.exit_code, 0) << step.output;
    const std::uint64_t from = wait_for_reference_change(before, gap_m);
    EXPECT_GT(from, 0u) << name << ": the reference never stepped";
    EXPECT_TRUE(wait_for_seq(from + 5000));
    const StepFigures f = step_figures(observer_->ticks(), from, 5000, gap_m, gap_m + step_m, ts);
    before = observer_->last_seq();
    step = installed_ctl(sdk, {"step", "0"});
    EXPECT_EQ(step.exit_code, 0) << step.output;
    const std::uint64_t back = wait_for_reference_change(before, gap_m + step_m);
    EXPECT_GT(back, 0u);
    EXPECT_TRUE(wait_for_seq(back + 4000));
    return f;
  };
  // A live switch to `key`: no bump, then it holds the gap for 0.3 s.
  auto switch_to = [&](const std::string& id, std::uint32_t key) {
    const std::uint64_t before = observer_->last_seq();
    // Retried until accepted, as SystemTest::activate_when_accepted does: on a loaded machine
    // the supervisor may not yet count a controller as tracking.
    CommandResult activate;
    EXPECT_TRUE(wait_until(
        [&] {
          activate = installed_ctl(sdk, {"activate", id});
          return activate.exit_code == 0;
        },
        20))
        << activate.output;
    const std::uint64_t first = wait_for_active(before, key);
    EXPECT_GT(first, 0u) << "the plant never switched to " << id;
    EXPECT_TRUE(wait_for_seq(first + 3000));
    const auto ticks = observer_->ticks();
    const auto* at = find_tick(ticks, first);
    const auto* previous = find_tick(ticks, first - 1);
    EXPECT_TRUE(at && previous);
    if (at && previous) {
      const double bump_v = std::abs(at->voltage_v - previous->voltage_v);
      std::printf("switch to %s at tick %llu: the applied voltage moved %.2e V\n", id.c_str(),
                  static_cast<unsigned long long>(first), bump_v);
      EXPECT_LT(bump_v, 0.01 * 60.0) << "bump at the switch to " << id;
    }
    double worst_m = 0.0;
    for (std::uint64_t k = first; k < first + 3000; ++k) {
      const auto* t = find_tick(ticks, k);
      EXPECT_NE(t, nullptr) << "tick " << k << " missing";
      if (t == nullptr) break;
      EXPECT_EQ(t->active_key, key) << "tick " << k;
      worst_m = std::max(worst_m, std::abs(t->gap_m - t->reference_m));
    }
    EXPECT_LT(worst_m, 0.01 * gap_m) << "gap error after the switch to " << id;
    return first;
  };

  const StepFigures pd_step = step_and_back("pd");
  const std::uint64_t to_lead_lag = switch_to("lead_lag", lead_lag_key);
  const StepFigures lead_lag_step = step_and_back("lead_lag");
  const std::uint64_t to_pd = switch_to("pd", pd_key);
  const std::uint64_t end = observer_->last_seq();

  // Every tick from levitation on: present, answered (no held voltage), and no trip latched.
  {
    const auto ticks = observer_->ticks();
    std::uint64_t missing = 0, held = 0;
    for (std::uint64_t k = lev; k <= end; ++k) {
      const auto* t = find_tick(ticks, k);
      if (t == nullptr) {
        ++missing;
      } else if (t->flags & wire::SAMPLE_FLAG_HOLDING) {
        ++held;
      }
    }
    EXPECT_EQ(missing, 0u) << "plant/trace ticks lost";
    EXPECT_EQ(held, 0u) << "deadline misses";
    for (std::uint64_t k = to_lead_lag; k < to_pd; ++k) {
      const auto* t = find_tick(ticks, k);
      if (t != nullptr) {
        EXPECT_EQ(t->active_key, lead_lag_key) << "tick " << k;
      }
    }
  }
  const wire::SupervisorState state = observer_->state();
  EXPECT_EQ(state.state(), wire::SUPERVISOR_STATE_LEVITATING);
  EXPECT_TRUE(state.latched_trips().empty()) << state.latched_trips().size() << " trip(s)";

  const long long pd_skipped = skipped_as_of("pd", end) - pd_skipped_before;
  const long long lead_lag_skipped = skipped_as_of("lead_lag", end) - lead_lag_skipped_before;
  const ComputeFigures pd_compute = compute_figures("pd");
  const ComputeFigures lead_lag_compute = compute_figures("lead_lag");
  std::printf(
      "\n                     built-in pd     lead_lag plugin   (same lockstep run, +0.5 mm step)\n"
      "2%% settling          %8.4f s      %8.4f s\n"
      "overshoot            %8.2f %%      %8.2f %%\n"
      "steady error         %8.3f um     %8.3f um   (mean of the last 0.1 s)\n"
      "compute p50          %8.2f us     %8.2f us   (track + step, median of %zu / %zu windows)\n"
      "compute p99          %8.2f us     %8.2f us   (median window)\n"
      "compute p99 worst    %8.2f us     %8.2f us   (worst window)\n"
      "samples skipped      %8lld        %8lld     (from levitation on)\n\n",
      pd_step.settling_s, lead_lag_step.settling_s, 100 * pd_step.overshoot,
      100 * lead_lag_step.overshoot, pd_step.steady_error_m * 1e6,
      lead_lag_step.steady_error_m * 1e6, pd_compute.p50_us, lead_lag_compute.p50_us,
      pd_compute.windows, lead_lag_compute.windows, pd_compute.p99_us, lead_lag_compute.p99_us,
      pd_compute.worst_p99_us, lead_lag_compute.worst_p99_us, pd_skipped, lead_lag_skipped);

  // The plugin's law on the rig, in this run: settles like the PD, holds the reference.
  EXPECT_LT(lead_lag_step.settling_s, 0.15);
  EXPECT_LT(lead_lag_step.settling_s, 1.25 * pd_step.settling_s);
  EXPECT_LT(lead_lag_step.overshoot, 0.05);
  EXPECT_LT(std::abs(lead_lag_step.steady_error_m), 2e-6);
  EXPECT_GT(lead_lag_compute.windows, 0u);
  EXPECT_EQ(lead_lag_skipped, 0);
  EXPECT_EQ(pd_skipped, 0);

  r = installed_ctl(sdk, {"land"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = installed_ctl(sdk, {"wait", "idle", "--timeout", "60"}, 70);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(observer_->state().latched_trips().empty());
}

}  // namespace
}  // namespace maglev::testing
