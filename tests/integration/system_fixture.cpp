#include "system_fixture.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <thread>

#include "tests/common/test_domain.h"

namespace maglev::testing {

namespace wire = transport::wire;

std::string binary(const std::string& name) { return std::string(MAGLEV_BIN_DIR) + "/" + name; }
std::string source_file(const std::string& relative) {
  if (!relative.empty() && relative.front() == '/') return relative;  // a test's own file
  return std::string(MAGLEV_SOURCE_DIR) + "/" + relative;
}

void Observer::watch_plant(transport::Participant& participant) {
  trace_ = std::make_unique<transport::Reader<wire::PlantTracePubSubType>>(
      participant, transport::topics::kPlantTrace, transport::QosRole::kTrace,
      [this](const wire::PlantTrace& t, const auto&) {
        std::lock_guard lock(mutex_);
        const bool with_scenario = t.scenario().size() == t.samples().size();
        for (std::size_t i = 0; i < t.samples().size(); ++i) {
          const auto& s = t.samples()[i];
          double worst_m = 0.0;
          const std::uint32_t n = std::min<std::uint32_t>(s.channel_count(), 8);
          for (std::uint32_t c = 0; c < n; ++c)
            worst_m = std::max(worst_m, std::abs(s.gap_m()[c] - s.reference_m()[c]));
          const double force_n = with_scenario && n > 0
                                     ? t.scenario()[i].disturbance_force_n()[n - 1]
                                     : std::numeric_limits<double>::quiet_NaN();
          ticks_.push_back({s.seq(), s.gap_m()[0], s.reference_m()[0], s.applied_voltage_v()[0],
                            s.active_controller_key(), s.plant_mode(), s.flags(), worst_m,
                            force_n});
        }
      });
}

Observer::Observer(transport::Participant& participant) {
  using transport::QosRole;
  state_reader_ = std::make_unique<transport::Reader<wire::SupervisorStatePubSubType>>(
      participant, transport::topics::kSupervisorState, QosRole::kLatched,
      [this](const wire::SupervisorState& s, const auto&) {
        std::lock_guard lock(mutex_);
        state_ = s;
      });
  event_reader_ = std::make_unique<transport::Reader<wire::SupervisorEventPubSubType>>(
      participant, transport::topics::kSupervisorEvent, QosRole::kEvent,
      [this](const wire::SupervisorEvent& e, const auto&) {
        std::lock_guard lock(mutex_);
        events_.push_back(e);
      });
}

std::vector<Observer::Tick> Observer::ticks() const {
  std::lock_guard lock(mutex_);
  return ticks_;
}
std::size_t Observer::tick_count() const {
  std::lock_guard lock(mutex_);
  return ticks_.size();
}
std::uint64_t Observer::last_seq() const {
  std::lock_guard lock(mutex_);
  return ticks_.empty() ? 0 : ticks_.back().seq;
}
wire::SupervisorState Observer::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}
std::vector<wire::SupervisorEvent> Observer::events() const {
  std::lock_guard lock(mutex_);
  return events_;
}

void SystemTest::SetUp() {
  // A domain no other test on this host is using (tests/common/test_domain.h), and each test
  // of a process (--gtest_repeat, a whole suite) another one first: the processes a test killed
  // stay discoverable for their lease, and the next must not see them.
  static int tests_started = 0;
  domain_ = test_support::lease_test_domain(tests_started++);
  setenv("MAGLEV_DDS_DOMAIN", std::to_string(domain_).c_str(), 1);
  char dir[] = "/tmp/maglev-it-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  work_dir_ = dir;
  if (secure_) {
    // A lab PKI of the test's own (deploy/security/make-lab-pki.sh), with one identity more
    // than the default set for the test's own participant.
    pki_ = work_dir_ / "pki";
    const CommandResult made = run_command(
        {source_file("deploy/security/make-lab-pki.sh"), pki_.string(), "--rig", rig_,
         "plant:plant", "supervisor:supervisor", "recorder:recorder", "servo:controller",
         "pd:controller", "operator:operator", "viewer:viewer", "observer:viewer"},
        work_dir_.string(), 60);
    ASSERT_EQ(made.exit_code, 0) << made.output;
  }
  transport::ParticipantConfig pc;
  pc.domain_id = domain_;
  pc.name = "integration_test";
  pc.rig = rig_;
  if (secure_) pc.identity = (pki_ / "observer").string();
  participant_ = std::make_unique<transport::Participant>(pc);
  observer_ = std::make_unique<Observer>(*participant_);
}

void SystemTest::TearDown() {
  for (auto& [name, p] : processes_) p->signal(SIGINT);
  for (auto& [name, p] : processes_) {
    if (p->wait(15) < 0) p->signal(SIGKILL);
  }
  if (HasFailure()) {
    std::cerr << logs();  // after the exit, so the final figures are in
    if (participant_) {
      std::cerr << "----- the test's own DDS participant: discovery -----\n";
      for (const auto& line : participant_->discovery_history()) std::cerr << line << "\n";
    }
  }
  processes_.clear();
  observer_.reset();
  participant_.reset();
  test_support::release_test_domain(domain_);
  if (!HasFailure()) std::filesystem::remove_all(work_dir_);
}

void SystemTest::start_supervisor() {
  const std::string config = supervisor_config_path();
  std::vector<std::string> argv{binary("supervisor"), "run", "--config", config};
  argv.insert(argv.end(), supervisor_extra_args_.begin(), supervisor_extra_args_.end());
  if (recorder_process_) {
    start_recorder();
    argv.insert(argv.end(), {"--recorder", "process"});
  }
  processes_["supervisor"] =
      std::make_unique<Process>("supervisor", as("supervisor", argv), work_dir_.string(),
                                (work_dir_ / "supervisor.log").string());
}

void SystemTest::start_recorder() {
  processes_["recorder"] = std::make_unique<Process>(
      "recorder", as("recorder", {binary("maglev-recorder"), "--config", supervisor_config_path()}),
      work_dir_.string(), (work_dir_ / "recorder.log").string());
}

std::string SystemTest::supervisor_config_path() const {
  return supervisor_config_.front() == '/' ? supervisor_config_ : source_file(supervisor_config_);
}

void SystemTest::start_plant() {
  std::vector<std::string> argv{binary("plant_server"), "--rig",
                                source_file("config/rigs/" + rig_ + ".yaml"), "--mode", plant_mode_,
                                // Generous: on a loaded 2-core machine a process can wait tens
                                // of milliseconds for a CPU, and a timeout is a deadline miss.
                                "--lockstep-timeout", "0.5"};
  argv.insert(argv.end(), plant_extra_args_.begin(), plant_extra_args_.end());
  if (recorder_process_) {
    // Tick 0 waits for both trace readers, the recorder's and the supervisor's, and the
    // recorder is heard (its status names the file) before the plant starts.
    argv.insert(argv.end(), {"--trace-readers", "2"});
    ASSERT_TRUE(wait_until([&] { return observer_->state().recording_path().size() > 0; }, 30))
        << "the supervisor never heard of the recorder process's file";
  }
  processes_["plant_server"] =
      std::make_unique<Process>("plant_server", as("plant", argv), work_dir_.string(),
                                (work_dir_ / "plant_server.log").string());
  // Subscribe to the trace only once the supervisor's recorder has it: the plant starts
  // ticking when its first trace reader matches, and that must be the recorder.
  ASSERT_TRUE(wait_until([&] { return observer_->state().last_plant_seq() > 0; }, 30))
      << "the supervisor never heard from the plant";
  observer_->watch_plant(*participant_);
}

Process& SystemTest::start_controller(const std::string& id, const std::string& yaml) {
  std::vector<std::string> argv{binary("controller_node"), "--config", source_file(yaml), "--rig",
                                rig_};
  if (const auto extra = controller_extra_args_.find(id); extra != controller_extra_args_.end()) {
    argv.insert(argv.end(), extra->second.begin(), extra->second.end());
  }
  auto p = std::make_unique<Process>(id, as(id, argv), work_dir_.string(),
                                     (work_dir_ / (id + ".log")).string());
  Process& ref = *p;
  processes_[id] = std::move(p);
  return ref;
}

std::vector<std::string> SystemTest::as(const std::string& identity,
                                        std::vector<std::string> argv) const {
  if (!secure_) return argv;
  argv.insert(argv.begin(), {"/usr/bin/env", "MAGLEV_DDS_IDENTITY=" + (pki_ / identity).string()});
  return argv;
}

CommandResult SystemTest::ctl(const std::vector<std::string>& args, double timeout_s) {
  std::vector<std::string> argv = as(ctl_identity_, {binary("supervisor"), "ctl", "--rig", rig_});
  if (secure_) {
    // Under DDS Security each ctl authenticates with every participant of the rig before it
    // finds the supervisor; on a loaded machine that took longer than ctl's default 20 s.
    argv.insert(argv.end(), {"--find-timeout", "40"});
    timeout_s = std::max(timeout_s, 60.0);
  }
  argv.insert(argv.end(), args.begin(), args.end());
  return run_command(argv, work_dir_.string(), timeout_s);
}

void SystemTest::arm() {
  CommandResult r;
  const bool armed = wait_until(
      [&] {
        r = ctl({"arm"});
        // On a loaded machine ctl can give up on a verdict that then comes: the next try is
        // refused because the rig is ARMED already, which is what was asked.
        return r.exit_code == 0 ||
               observer_->state().state() == transport::wire::SUPERVISOR_STATE_ARMED;
      },
      30);
  ASSERT_TRUE(armed) << "arm never accepted: " << r.output;
}

bool SystemTest::activate_when_accepted(const std::string& id, double timeout_s,
                                        std::string* answer) {
  CommandResult r;
  const bool accepted = wait_until(
      [&] {
        r = ctl({"activate", id});
        return r.exit_code == 0;
      },
      timeout_s);
  if (answer != nullptr) *answer = r.output;
  return accepted;
}

std::uint64_t SystemTest::levitate_with(const std::string& controller_id, const std::string& yaml) {
  start_supervisor();
  if (!wait_until([&] { return observer_->state().heartbeat() > 0; }, 20)) {
    ADD_FAILURE() << "no supervisor heartbeat";
    return 0;
  }
  start_plant();
  start_controller(controller_id, yaml);
  arm();
  const CommandResult levitate = ctl({"levitate"});
  if (levitate.exit_code != 0) {
    ADD_FAILURE() << "levitate: " << levitate.output;
    return 0;
  }
  return wait_for_levitation(60);
}

std::uint64_t SystemTest::wait_for_levitation(double timeout_s) {
  std::uint64_t lev = 0;
  const bool levitated = wait_until(
      [&] {
        for (const auto& t : observer_->ticks()) {
          if (t.plant_mode == wire::PLANT_MODE_LEVITATE) {
            lev = t.seq;
            return true;
          }
        }
        return false;
      },
      timeout_s);
  EXPECT_TRUE(levitated) << "the plant never entered LEVITATE";
  return lev;
}

std::filesystem::path SystemTest::stop_and_get_recording() {
  // The supervisor first (it lands and disarms), then a recorder process, which records that.
  for (const char* name : {"supervisor", "recorder"}) {
    auto it = processes_.find(name);
    if (it == processes_.end() || !it->second->running()) continue;
    it->second->signal(SIGINT);
    EXPECT_EQ(it->second->wait(30), 0) << name << " did not exit cleanly";
  }
  return newest_recording();
}

std::filesystem::path SystemTest::newest_recording() const {
  std::filesystem::path newest;
  for (const auto& entry : std::filesystem::directory_iterator(work_dir_ / "recordings")) {
    if (entry.path().extension() == ".mcap") newest = entry.path();
  }
  return newest;
}

std::string SystemTest::logs() const {
  std::string all;
  for (const auto& [name, p] : processes_) all += "----- " + name + " -----\n" + p->log() + "\n";
  return all;
}

}  // namespace maglev::testing
