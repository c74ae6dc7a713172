// idl/PROTOCOL.md's "Writing a controller in another language" is enough: the ball levitates
// under the built-in PD, maglev-raw-dds-controller (examples/raw_dds_controller, written from
// the document alone on Fast DDS's public API) joins as a second process, the supervisor accepts
// it and switches to it live, the ball stays up under it with the plant applying its commands,
// and the rig switches back and lands. The plant runs lockstep with the loop channel on, so pd
// answers through shared memory and the raw controller over DDS, and every tick waits for both.
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <regex>

#include "loop_fixture.h"
#include "tools/review/recording.h"

namespace maglev::testing {
namespace {

namespace wire = transport::wire;

const std::string kRawId = "raw_pd";
const std::uint32_t kRaw = transport::controller_key(kRawId);
const std::uint32_t kPd = transport::controller_key("pd");

class RawDdsController : public LoopTest {
 protected:
  void TearDown() override {
    // Before the fixture's participant, which they were created on, goes.
    status_reader_.reset();
    command_reader_.reset();
    LoopTest::TearDown();
  }

  /// config/supervisor/ball.yaml with pd as the controller ARM makes active.
  void use_pd_as_default() {
    std::ifstream in(source_file("config/supervisor/ball.yaml"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string from = "default_controller: servo";
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, from.size(), "default_controller: pd   ");
    const auto path = work_dir_ / "supervisor-pd.yaml";
    std::ofstream(path) << text;
    supervisor_config_ = path.string();
  }

  /// The raw controller's statuses and commands as the test's own participant sees them.
  void watch_raw_controller() {
    status_reader_ = std::make_unique<transport::Reader<wire::ControllerStatusPubSubType>>(
        *participant_, transport::topics::kControllerStatus, transport::QosRole::kStatus,
        [this](const wire::ControllerStatus& s, const auto&) {
          std::lock_guard lock(mutex_);
          if (s.controller_id().to_string() == "pd") pd_status_ = s;
          if (s.controller_id().to_string() != kRawId) return;
          raw_status_ = s;
          ++raw_statuses_;
        });
    command_reader_ = std::make_unique<transport::Reader<wire::VoltageCommandPubSubType>>(
        *participant_, transport::topics::kControllerCommand, transport::QosRole::kCommand,
        [this](const wire::VoltageCommand& c, const auto&) {
          if (c.controller_key() != kRaw) return;
          std::lock_guard lock(mutex_);
          raw_commands_[c.sample_seq()] = c.voltage_v()[0];
        });
  }

  std::optional<wire::ControllerStatus> raw_status() const {
    std::lock_guard lock(mutex_);
    if (raw_statuses_ == 0) return std::nullopt;
    return raw_status_;
  }

  /// "compute p50/p99 X/Y us" of the newest status of each, for the log: the same run's figures
  /// of the program over DDS and of controller_node on the loop channel.
  std::string compute_figures() const {
    std::lock_guard lock(mutex_);
    char text[160];
    std::snprintf(text, sizeof text, "compute p50/p99: %s %.1f/%.1f us, pd %.1f/%.1f us",
                  kRawId.c_str(), raw_status_.compute_p50_ns() * 1e-3,
                  raw_status_.compute_p99_ns() * 1e-3, pd_status_.compute_p50_ns() * 1e-3,
                  pd_status_.compute_p99_ns() * 1e-3);
    return text;
  }

  std::map<std::uint64_t, double> raw_commands() const {
    std::lock_guard lock(mutex_);
    return raw_commands_;
  }

  /// Retries `ctl activate id` (bounded) and returns the seq the supervisor announced.
  std::uint64_t activate(const std::string& id) {
    const std::size_t events_before = observer_->events().size();
    std::string answer;
    EXPECT_TRUE(activate_when_accepted(id, 20, &answer))
        << "activate " << id << " never accepted: " << answer;
    std::uint64_t announced = 0;
    EXPECT_TRUE(wait_until(
        [&] {
          const auto events = observer_->events();
          for (std::size_t i = events_before; i < events.size(); ++i) {
            std::smatch m;
            const std::string text = events[i].text().to_string();
            if (events[i].kind() == wire::EVENT_SWITCH && events[i].subject() == id &&
                std::regex_search(text, m, std::regex("at seq ([0-9]+)"))) {
              announced = std::stoull(m[1]);
              return true;
            }
          }
          return false;
        },
        10))
        << "no switch event for " << id;
    return announced;
  }

  mutable std::mutex mutex_;
  wire::ControllerStatus raw_status_, pd_status_;
  std::size_t raw_statuses_ = 0;
  std::map<std::uint64_t, double> raw_commands_;
  std::unique_ptr<transport::Reader<wire::ControllerStatusPubSubType>> status_reader_;
  std::unique_ptr<transport::Reader<wire::VoltageCommandPubSubType>> command_reader_;
};

TEST_F(RawDdsController, TheSupervisorSwitchesToItLiveAndBackAndTheBallStaysUp) {
  use_pd_as_default();
  ASSERT_FALSE(HasFatalFailure());
  const std::uint64_t lev = levitate_with("pd", "config/controllers/ball_pd.yaml");
  ASSERT_NE(lev, 0u);
  watch_raw_controller();
  ASSERT_TRUE(wait_for_seq(lev + 5000)) << "levitation never settled under pd";

  processes_[kRawId] = std::make_unique<Process>(
      kRawId,
      std::vector<std::string>{binary("maglev-raw-dds-controller"), "--rig", rig_, "--id", kRawId},
      work_dir_.string(), (work_dir_ / (kRawId + ".log")).string());

  // What the supervisor judges (PROTOCOL.md, "Status heartbeat"), as the test's participant
  // hears it.
  ASSERT_TRUE(wait_until(
      [&] {
        const auto s = raw_status();
        return s && s->tracking() && s->shadow_ok() &&
               s->state() == wire::CONTROLLER_STATE_STANDBY && s->commands_sent() > 0;
      },
      20))
      << "the raw controller never reported tracking, shadow_ok and STANDBY";
  {
    const wire::ControllerStatus s = *raw_status();
    EXPECT_EQ(s.controller_key(), kRaw);
    EXPECT_EQ(s.channel_count(), 1u);
    EXPECT_EQ(s.voltage_min_v(), -30.0);
    EXPECT_EQ(s.voltage_max_v(), 30.0);
    EXPECT_FALSE(s.origin().to_string().empty());
    EXPECT_GT(s.claim_since_wall_ns(), 0);
  }

  const std::uint64_t to_raw = activate(kRawId);
  ASSERT_NE(to_raw, 0u);
  ASSERT_TRUE(wait_for_seq(to_raw + 2000, 60)) << describe_trips();
  // A reference step of +0.2 mm under it (step_rate_m_s 0: a true step), 0.8 s to settle.
  const CommandResult stepped = ctl({"step", "0.0002"});
  ASSERT_EQ(stepped.exit_code, 0) << stepped.output;
  constexpr double kStepped = 1.8e-3;
  std::uint64_t step_at = 0;
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& t : observer_->ticks()) {
          if (t.seq > to_raw && std::abs(t.reference_m - kStepped) < 1e-9) {
            step_at = t.seq;
            return true;
          }
        }
        return false;
      },
      20))
      << "the reference never stepped";
  ASSERT_TRUE(wait_for_seq(step_at + 8000, 60)) << describe_trips();
  {
    const auto ticks = observer_->ticks();
    const auto commands = raw_commands();
    const auto* before = find(ticks, to_raw - 1);
    const auto* at = find(ticks, to_raw);
    ASSERT_NE(before, nullptr);
    ASSERT_NE(at, nullptr);
    EXPECT_EQ(before->active_key, kPd);
    EXPECT_EQ(at->active_key, kRaw) << "the plant did not switch at the announced tick";
    EXPECT_LT(std::abs(at->voltage_v - before->voltage_v), 0.01 * 60.0) << "bump at the switch";
    double worst_before_step_m = 0.0, peak_m = 0.0;
    std::size_t compared = 0;
    for (std::uint64_t k = to_raw; k <= step_at + 8000; ++k) {
      const auto* t = find(ticks, k);
      ASSERT_NE(t, nullptr) << "tick " << k << " missing";
      ASSERT_EQ(t->active_key, kRaw) << "tick " << k;
      ASSERT_EQ(t->plant_mode, wire::PLANT_MODE_LEVITATE) << "tick " << k;
      ASSERT_FALSE(t->flags & wire::SAMPLE_FLAG_HOLDING) << "deadline miss at " << k;
      if (k < step_at) worst_before_step_m = std::max(worst_before_step_m, t->worst_error_m);
      if (k >= step_at) peak_m = std::max(peak_m, t->gap_m);
      // u_k is the raw controller's answer to sample k-1, to the bit.
      if (const auto c = commands.find(k - 1); c != commands.end()) {
        EXPECT_EQ(t->voltage_v, c->second) << "tick " << k;
        ++compared;
      }
    }
    const double final_m = find(ticks, step_at + 8000)->gap_m;
    const double overshoot = (peak_m - kStepped) / 2e-4;
    std::printf(
        "under %s: worst |gap - reference| %.3f um before the step; after +0.2 mm, overshoot "
        "%.1f %% and %.3f um off after 0.8 s; %zu applied voltages compared with its commands\n",
        kRawId.c_str(), 1e6 * worst_before_step_m, 100 * overshoot,
        1e6 * std::abs(final_m - kStepped), compared);
    EXPECT_LT(worst_before_step_m, 0.01 * 1.6e-3) << "the ball wandered under the raw controller";
    EXPECT_LT(overshoot, 0.2) << "its step response is not the PD's (-50 +/- 30j)";
    EXPECT_LT(std::abs(final_m - kStepped), 0.01 * kStepped) << "the step did not settle";
    // Best effort to the test's reader: most, not all, of its commands arrive here too.
    EXPECT_GT(compared, (step_at + 8000 - to_raw) / 2) << "too few of its commands seen";
    const wire::SupervisorState state = observer_->state();
    EXPECT_EQ(state.state(), wire::SUPERVISOR_STATE_LEVITATING) << describe_trips();
    EXPECT_EQ(state.latched_trips().size(), 0u) << describe_trips();
    EXPECT_EQ(state.active_controller_id().to_string(), kRawId);
    const auto s = raw_status();
    ASSERT_TRUE(s);
    EXPECT_EQ(s->state(), wire::CONTROLLER_STATE_ACTIVE);
    std::printf("%s\n", compute_figures().c_str());
  }

  const std::uint64_t to_pd = activate("pd");
  ASSERT_NE(to_pd, 0u);
  ASSERT_TRUE(wait_for_seq(to_pd + 3000, 60)) << describe_trips();
  {
    const auto ticks = observer_->ticks();
    for (std::uint64_t k = to_pd - 100; k <= to_pd + 3000; ++k) {
      const auto* t = find(ticks, k);
      ASSERT_NE(t, nullptr) << "tick " << k << " missing";
      ASSERT_EQ(t->active_key, k < to_pd ? kRaw : kPd) << "tick " << k;
      ASSERT_FALSE(t->flags & wire::SAMPLE_FLAG_HOLDING) << "deadline miss at " << k;
    }
    EXPECT_LT(std::abs(find(ticks, to_pd)->voltage_v - find(ticks, to_pd - 1)->voltage_v),
              0.01 * 60.0)
        << "bump at the switch back";
    EXPECT_LT(std::abs(find(ticks, to_pd + 3000)->gap_m - kStepped), 0.01 * kStepped);
  }

  land_on_request();
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_EQ(observer_->state().latched_trips().size(), 0u) << describe_trips();

  // Its ControllerInfo and statuses are in the recording, like a controller_node's.
  const auto path = stop_and_get_recording();
  ASSERT_FALSE(path.empty());
  const review::Recording rec = review::load_recording(path.string());
  const auto info = rec.metadata.find("controller/" + kRawId);
  ASSERT_NE(info, rec.metadata.end()) << "no ControllerInfo of the raw controller recorded";
  EXPECT_EQ(info->second.at("type"), "raw_dds_pd");
  EXPECT_NE(info->second.at("yaml").find("kp_a_per_m"), std::string::npos);
  EXPECT_EQ(rec.controller_name(kRaw), kRawId);

  // The plant goes while both controllers still answer, so every lockstep timeout it counted
  // was a wait for an answer that did not come. A key waited for in vain costs hold_ticks (50)
  // of them before the plant stops waiting; one or two are a loaded machine stalling a process
  // for the 0.5 s timeout (seen once in CI), not the protocol.
  Process& plant = *processes_.at("plant_server");
  plant.signal(SIGINT);
  ASSERT_EQ(plant.wait(30), 0) << plant.log();
  std::smatch timeouts;
  const std::string plant_log = plant.log();
  ASSERT_TRUE(std::regex_search(plant_log, timeouts, std::regex("lockstep timeouts ([0-9]+)")))
      << plant_log;
  EXPECT_LE(std::stoull(timeouts[1]), 2u) << "the lockstep plant waited in vain";

  Process& raw = *processes_.at(kRawId);
  raw.signal(SIGINT);
  EXPECT_EQ(raw.wait(15), 0) << raw.log();
  EXPECT_NE(processes_.at("pd")->log().find("loop channel: answering plant_server"),
            std::string::npos)
      << "pd was to answer through the loop channel, the raw controller over DDS";
}

}  // namespace
}  // namespace maglev::testing
