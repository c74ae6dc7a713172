// The fault matrix of issue "fault isolation": kills and stops of every process of the rig, a
// controller restarted under the id of a stopped one, and the shared memory a killed run leaves
// behind, each with the plant in lockstep and in paced mode. Asserted every time: the plant
// process survives (unless it was the target), the ball lands under the plant's guard within the
// landing time or flies on as designed, the supervisor latches the right trip naming the right
// subject (unless it was the target), and the recording reads back complete.
//
// `make test` runs the short form: every case in lockstep, the paced ones marked below (the rest
// skip unless MAGLEV_FAULTS_LONG=1). tests/faults/run.sh runs the long form: every case in both
// modes, repeated, under CPU load.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "config/rig_config.h"
#include "loop_fixture.h"
#include "tools/review/recording.h"
#include "transport/mcap/mcap_reader.h"

namespace maglev::testing {
namespace {

namespace wire = transport::wire;
namespace fs = std::filesystem;

const std::uint32_t kServo = transport::controller_key("servo");
const std::uint32_t kPd = transport::controller_key("pd");

// The levitation ramp (1.4 mm at 4 mm/s: 3500 ticks) and a little hold: faults hit a settled ball.
constexpr std::uint64_t kSettleTicks = 5000;
// How long the ball must fly on after a fault that is designed to leave it flying [ticks].
constexpr std::uint64_t kFlyOnTicks = 10000;
// |gap - reference| that still counts as flying as before (5 % of the 1.6 mm gap) [m].
constexpr double kFlyingToleranceM = 0.05 * 1.6e-3;

bool long_form() {
  const char* v = std::getenv("MAGLEV_FAULTS_LONG");
  return v != nullptr && *v != '\0' && std::strcmp(v, "0") != 0;
}

/// Where the guard's landing went after a fault: the first held tick, the first FALLBACK tick,
/// and the first OFF tick after it (0: none).
struct Landing {
  std::uint64_t first_hold = 0, guard = 0, off = 0;
};

/// Every /dev/shm file a process maps or has open (Fast DDS ports, segments, data-sharing pools).
std::set<std::string> shm_files_of(int pid) {
  std::set<std::string> files;
  std::ifstream maps("/proc/" + std::to_string(pid) + "/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto at = line.find("/dev/shm/");
    if (at == std::string::npos) continue;
    std::string path = line.substr(at);
    if (const auto deleted = path.find(" (deleted)"); deleted != std::string::npos) continue;
    files.insert(path);
  }
  std::error_code ec;
  for (const auto& fd : fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
    const fs::path target = fs::read_symlink(fd.path(), ec);
    // An fd on a file already unlinked reads "/dev/shm/x (deleted)": not a file to keep.
    if (!ec && target.string().rfind("/dev/shm/", 0) == 0 &&
        target.string().find(" (deleted)") == std::string::npos) {
      files.insert(target.string());
    }
  }
  return files;
}

class FaultMatrix : public LoopTest, public ::testing::WithParamInterface<std::string> {
 protected:
  FaultMatrix() : rig_config_(config::load_rig(source_file("config/rigs/ball.yaml"))) {
    plant_mode_ = GetParam();
    // What a real rig runs (`--peer-isolation auto` with --io udp): no memory shared with any
    // controller. The simulator's default, data sharing, trades that for loop timing
    // (plant_server/README.md); with it a controller killed or stopped at the wrong instant
    // lands the ball.
    plant_extra_args_ = {"--peer-isolation", "on"};
  }

  bool paced() const { return plant_mode_ == "paced"; }
  /// The short form's time budget leaves these out in paced mode; the long form runs them.
  bool skip_paced_in_short_form() const { return paced() && !long_form(); }
  int hold_ticks() const { return rig_config_.guard.hold_ticks; }
  /// Guard takeover to OFF: the ramp from the operating gap to beyond the support at the
  /// guard's landing rate, then the confirmation on the support, with 0.1 s to spare [ticks].
  std::uint64_t landing_ticks() const {
    const auto& ball = rig_config_.ball;
    const double landing_s =
        (ball.support_gap_m + rig_config_.guard.landing_overshoot_m - ball.operating_gap_m) /
        rig_config_.guard.landing_rate_m_s;
    return static_cast<std::uint64_t>((landing_s + 0.1) / rig_config_.sample_period_s);
  }

  Process& process(const std::string& name) { return *processes_.at(name); }
  void kill_and_reap(const std::string& name) {
    process(name).signal(SIGKILL);
    EXPECT_GE(process(name).wait(10), 0) << name << " did not die of SIGKILL";
  }
  /// SIGSTOP, `seconds` of wall time, SIGCONT: in one piece, so no failed assertion can leave
  /// a process stopped (the teardown's SIGINT would wait for it in vain).
  void stop_for(const std::string& name, double seconds) {
    process(name).signal(SIGSTOP);
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    process(name).signal(SIGCONT);
  }
  void expect_running(const std::string& name) {
    EXPECT_TRUE(process(name).running()) << name << " died:\n" << process(name).log();
  }

  /// The first tick after `seq` in `mode`, or 0.
  std::uint64_t first_after(std::uint64_t seq, std::uint32_t mode) const {
    for (const auto& t : observer_->ticks()) {
      if (t.seq > seq && t.plant_mode == mode) return t.seq;
    }
    return 0;
  }
  bool wait_for_mode_after(std::uint64_t seq, std::uint32_t mode, double timeout_s) {
    return wait_until([&] { return first_after(seq, mode) != 0; }, timeout_s);
  }

  Landing landing_after(std::uint64_t seq) const {
    Landing l;
    for (const auto& t : observer_->ticks()) {
      if (t.seq <= seq) continue;
      if (!l.first_hold && !l.guard && (t.flags & wire::SAMPLE_FLAG_HOLDING)) l.first_hold = t.seq;
      if (!l.guard && t.plant_mode == wire::PLANT_MODE_FALLBACK) l.guard = t.seq;
      if (l.guard && !l.off && t.plant_mode == wire::PLANT_MODE_OFF) l.off = t.seq;
    }
    return l;
  }

  /// The guard took over after `seq` and landed the ball within the landing time: LANDED and
  /// 0 V at OFF, and nobody energises the coils again afterwards (until the next LEVITATE).
  Landing expect_guard_landing(std::uint64_t seq) {
    EXPECT_TRUE(wait_for_landing_after(seq, 120)) << "the plant never landed";
    const Landing l = landing_after(seq);
    EXPECT_NE(l.guard, 0u) << "the plant's guard never took over";
    EXPECT_NE(l.off, 0u);
    if (l.guard == 0 || l.off == 0) return l;
    EXPECT_LE(l.off - l.guard, landing_ticks()) << "the guard's landing took too long";
    const auto ticks = observer_->ticks();
    const auto* off = find(ticks, l.off);
    EXPECT_NE(off, nullptr) << "tick " << l.off << " missing from plant/trace";
    if (off == nullptr) return l;
    EXPECT_TRUE(off->flags & wire::SAMPLE_FLAG_LANDED);
    EXPECT_EQ(off->voltage_v, 0.0);
    return l;
  }

  /// A lost active controller: misses 1 … hold_ticks−1 hold its last voltage (a zero-order hold,
  /// LEVITATE or LAND: the supervisor may already have asked for a landing), miss hold_ticks
  /// hands over to the guard, which lands the ball.
  void expect_hold_then_guard_landing(std::uint64_t seq) {
    const Landing l = expect_guard_landing(seq);
    ASSERT_NE(l.first_hold, 0u) << "no held tick before the guard took over";
    ASSERT_NE(l.guard, 0u);
    // No peer shares a lock with the plant's threads (--peer-isolation on above), so none of
    // them may die of a kill, and the guard takes over exactly after hold_ticks - 1 held ticks.
    EXPECT_EQ(process("plant_server").log().find("a DDS thread died"), std::string::npos)
        << "plant_server lost a DDS thread to the kill";
    EXPECT_EQ(l.guard - l.first_hold, static_cast<std::uint64_t>(hold_ticks() - 1));
    const auto ticks = observer_->ticks();
    const auto* first_hold = find(ticks, l.first_hold);
    ASSERT_NE(first_hold, nullptr) << "tick " << l.first_hold << " missing from plant/trace";
    const double held = first_hold->voltage_v;
    for (std::uint64_t k = l.first_hold; k < l.guard; ++k) {
      const auto* t = find(ticks, k);
      ASSERT_NE(t, nullptr) << "tick " << k << " missing from plant/trace";
      EXPECT_EQ(t->voltage_v, held) << "not a zero-order hold at " << k;
      EXPECT_TRUE(t->plant_mode == wire::PLANT_MODE_LEVITATE ||
                  t->plant_mode == wire::PLANT_MODE_LAND)
          << "mode " << t->plant_mode << " at " << k;
    }
  }

  /// No energised tick after the guard's landing at `off` (a stale directive must not wake the
  /// coils of a landed plant).
  void expect_stays_off(std::uint64_t off) {
    for (const auto& t : observer_->ticks()) {
      if (t.seq <= off) continue;
      ASSERT_FALSE(t.flags & wire::SAMPLE_FLAG_ENERGISED)
          << "the landed plant was energised again at " << t.seq << " (mode " << t.plant_mode
          << ")";
    }
  }

  /// The ball flies on after `seq`, up to the newest tick and for kFlyOnTicks at least: every
  /// tick there LEVITATE under `key`, near its reference, each hold shorter than the guard's
  /// limit. Returns the held ticks.
  int expect_flies_on(std::uint64_t seq, std::uint32_t key = kServo) {
    const std::uint64_t to = std::max(seq + kFlyOnTicks, observer_->last_seq());
    EXPECT_TRUE(wait_for_seq(to)) << "the plant stopped ticking";
    const auto ticks = observer_->ticks();
    int held = 0, longest_hold = 0, run = 0;
    for (std::uint64_t k = seq + 1; k <= to; ++k) {
      const auto* t = find(ticks, k);
      EXPECT_NE(t, nullptr) << "tick " << k << " missing from plant/trace";
      if (t == nullptr) return held;
      EXPECT_EQ(t->plant_mode, wire::PLANT_MODE_LEVITATE) << "at " << k;
      EXPECT_EQ(t->active_key, key) << "at " << k;
      EXPECT_LT(t->worst_error_m, kFlyingToleranceM) << "at " << k;
      if (t->plant_mode != wire::PLANT_MODE_LEVITATE || t->worst_error_m >= kFlyingToleranceM)
        return held;
      run = (t->flags & wire::SAMPLE_FLAG_HOLDING) ? run + 1 : 0;
      held += run > 0 ? 1 : 0;
      longest_hold = std::max(longest_hold, run);
    }
    EXPECT_LT(longest_hold, hold_ticks());
    std::cout << "flew on: " << held << " held tick(s) in " << to - seq << ", longest hold "
              << longest_hold << "\n";
    return held;
  }

  /// After a fault the rig should ride out: long enough for every liveness timeout to have
  /// fired if it was going to (controller lost 0.5 s, heartbeat 1 s).
  static void give_the_timeouts_time() { std::this_thread::sleep_for(std::chrono::seconds(1)); }

  void expect_no_trips() {
    EXPECT_TRUE(observer_->state().latched_trips().empty()) << describe_trips();
    EXPECT_EQ(observer_->state().state(), wire::SUPERVISOR_STATE_LEVITATING) << describe_trips();
  }
  void expect_trip(std::uint32_t cause, const std::string& subject) {
    EXPECT_TRUE(wait_for_trip(cause, subject, 20))
        << "no latched trip " << cause << " naming '" << subject << "'; " << describe_trips();
  }

  /// A standby whose loss the supervisor noticed without a trip: it can no longer be activated.
  void expect_activation_refused(const std::string& id) {
    const CommandResult r = ctl({"activate", id});
    EXPECT_NE(r.exit_code, 0) << "activating the lost '" << id << "' was accepted: " << r.output;
  }
  /// Retries `ctl activate id` until accepted (a resumed process needs a moment to be live again),
  /// then waits for the plant to switch to it.
  void activate_when_live(const std::string& id, std::uint32_t key) {
    std::string answer;
    ASSERT_TRUE(activate_when_accepted(id, 30, &answer))
        << "activate " << id << " never accepted: " << answer;
    ASSERT_TRUE(wait_until(
        [&] {
          const auto ticks = observer_->ticks();
          return !ticks.empty() && ticks.back().active_key == key;
        },
        30))
        << "the plant never switched to " << id;
  }

  /// "host:pid" of a process started here: the origin its statuses carry.
  static std::string origin_of(const Process& p) {
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    return std::string(host) + ":" + std::to_string(p.pid());
  }
  /// The first supervisor event of `kind` about `subject` whose text holds `needle`, waited for.
  std::string wait_for_event(std::uint32_t kind, const std::string& subject,
                             const std::string& needle = {}) {
    std::string text;
    EXPECT_TRUE(wait_until(
        [&] {
          for (const auto& e : observer_->events()) {
            if (e.kind() == kind && e.subject() == subject &&
                e.text().to_string().find(needle) != std::string::npos) {
              text = e.text().to_string();
              return true;
            }
          }
          return false;
        },
        30))
        << "no event of kind " << kind << " about '" << subject << "' with '" << needle << "'";
    return text;
  }

  config::RigConfig rig_config_;
};

// ---- SIGKILL ------------------------------------------------------------------------------

TEST_P(FaultMatrix, SigkillOfTheActiveControllerHoldsThenLandsAndTripsNamingIt) {
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  kill_and_reap("servo");
  expect_hold_then_guard_landing(before);
  expect_trip(wire::TRIP_CONTROLLER_LOST, "servo");
  bool event = false;
  for (const auto& e : observer_->events()) {
    event = event || (e.kind() == wire::EVENT_TRIP &&
                      e.trip_cause() == wire::TRIP_CONTROLLER_LOST && e.subject() == "servo");
  }
  EXPECT_TRUE(event) << "no trip event naming servo";
  expect_running("plant_server");
  expect_running("pd");
  ASSERT_TRUE(
      wait_until([&] { return observer_->state().state() == wire::SUPERVISOR_STATE_IDLE; }, 20))
      << describe_trips();
  stop_and_expect_complete_recording();
}

// A standby is nobody's safety: its loss trips nothing, the active controller flies on, and the
// supervisor knows (it refuses to switch to it).
TEST_P(FaultMatrix, SigkillOfTheStandbyControllerLeavesTheBallFlyingWithoutATrip) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  kill_and_reap("pd");
  give_the_timeouts_time();
  expect_flies_on(before);
  expect_running("plant_server");
  expect_no_trips();
  expect_activation_refused("pd");
  land_on_request();
  stop_and_expect_complete_recording();
}

// A supervisor crash must neither drop the ball (the plant's guard lands it when the heartbeat
// stops) nor the recording: the recorder flushes its chunk at least every 50 ms, so the file it
// leaves behind, without summary or footer, holds all but the last 50 ms plus what the recorder
// thread had not yet been scheduled to compress and write (measured 0–147 ms of wall time on two
// loaded cores, whatever the tick rate; a flush bound only by chunk size would lose seconds), and
// `maglev-review recover` turns it into a complete, indexed file that Foxglove's readers open.
TEST_P(FaultMatrix, SigkillOfTheSupervisorLandsTheBallAndLeavesARecoverableRecording) {
  levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t s0 = observer_->last_seq();
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const std::uint64_t s1 = observer_->last_seq();
  const double ticks_per_s =
      static_cast<double>(s1 - s0) /
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::uint64_t killed_at = observer_->last_seq();
  const auto killed_wall = std::chrono::steady_clock::now();
  kill_and_reap("supervisor");

  // The guard's takeover on the lost heartbeat, in wall time, with a second for delivery.
  ASSERT_TRUE(wait_for_mode_after(killed_at, wire::PLANT_MODE_FALLBACK,
                                  rig_config_.guard.supervisor_timeout_s + 1.0))
      << "no guard takeover within the heartbeat timeout";
  const double takeover_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_wall).count();
  const Landing l = expect_guard_landing(killed_at);
  EXPECT_EQ(l.first_hold, 0u) << "held ticks: the controllers were alive";
  std::cout << "guard took over " << takeover_s << " s after the kill\n";
  expect_running("plant_server");
  expect_running("servo");
  expect_running("pd");

  const fs::path crashed = newest_recording();
  ASSERT_FALSE(crashed.empty()) << "no recording written";
  EXPECT_TRUE(review::load_recording(crashed.string()).recovered) << "it had a footer?";
  const auto recovered = work_dir_ / "recovered.mcap";
  const CommandResult r =
      run_command({binary("maglev-review"), "recover", crashed.string(), recovered.string()},
                  work_dir_.string(), 120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::cout << r.output;

  mcap::Reader reader(recovered.string());
  EXPECT_FALSE(reader.recovered()) << "the recovered file has no valid footer";
  const std::vector<std::string> problems = reader.verify();
  EXPECT_TRUE(problems.empty()) << problems.front();
  const review::Recording rec = review::load_recording(recovered.string());
  ASSERT_GT(rec.plant.size(), 0u);
  EXPECT_EQ(rec.plant.seq.front(), 0u);
  EXPECT_EQ(rec.missing_samples, 0u);
  EXPECT_EQ(rec.seq_gaps, 0u);
  EXPECT_EQ(rec.plant.size(), rec.plant.seq.back() - rec.plant.seq.front() + 1);
  const double lost_s = killed_at > rec.plant.seq.back()
                            ? static_cast<double>(killed_at - rec.plant.seq.back()) / ticks_per_s
                            : 0.0;
  std::cout << "supervisor SIGKILLed at plant seq " << killed_at << "; the recording holds up to "
            << rec.plant.seq.back() << ": " << lost_s * 1e3 << " ms lost (at " << ticks_per_s
            << " ticks/s)\n";
  EXPECT_LE(lost_s, 0.2);

  if (!paced() || long_form()) expect_foxglove_decodes(recovered);
}

// With the recorder in a process of its own (`supervisor run --recorder process`), a supervisor
// crash is recorded like anything else: the file runs on through the guard's landing, every
// tick, and closes with its footer when the recorder is stopped.
TEST_P(FaultMatrix, SigkillOfTheSupervisorIsRecordedThroughTheLandingByTheRecorderProcess) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  recorder_process_ = true;
  levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  const std::string reported = observer_->state().recording_path().to_string();
  ASSERT_FALSE(reported.empty()) << "the supervisor names no recording";
  const std::uint64_t killed_at = observer_->last_seq();
  kill_and_reap("supervisor");
  ASSERT_TRUE(wait_for_mode_after(killed_at, wire::PLANT_MODE_FALLBACK,
                                  rig_config_.guard.supervisor_timeout_s + 1.0))
      << "no guard takeover within the heartbeat timeout";
  const Landing l = expect_guard_landing(killed_at);
  ASSERT_NE(l.off, 0u);
  for (const char* name : {"plant_server", "servo", "pd", "recorder"}) expect_running(name);
  // A little of the landed rig as well, then the recorder's own orderly stop.
  ASSERT_TRUE(wait_for_seq(l.off + 1000));
  const std::uint64_t seen = observer_->last_seq();
  process("recorder").signal(SIGINT);
  ASSERT_EQ(process("recorder").wait(30), 0) << process("recorder").log();

  const fs::path path = newest_recording();
  EXPECT_EQ(path.string(), (work_dir_ / reported).lexically_normal().string())
      << "the supervisor reported " << reported;
  expect_complete_recording(path, seen);
  review::Recording rec = review::load_recording(path.string());
  EXPECT_EQ(rec.metadata["software"]["name"], "maglev-hil maglev-recorder");
  // The landing itself is in the file: the guard's takeover and the OFF tick, landed at 0 V.
  ASSERT_GT(rec.plant.size(), l.off);
  const std::size_t off = l.off - rec.plant.seq.front();
  EXPECT_EQ(rec.plant.plant_mode[l.guard - rec.plant.seq.front()], wire::PLANT_MODE_FALLBACK);
  EXPECT_EQ(rec.plant.plant_mode[off], wire::PLANT_MODE_OFF);
  EXPECT_TRUE(rec.plant.flags[off] & wire::SAMPLE_FLAG_LANDED);
  EXPECT_EQ(rec.plant.voltage(off), 0.0);
  // The supervisor's last state before it died is in the file as well, LEVITATING.
  ASSERT_FALSE(rec.states.empty());
  EXPECT_EQ(rec.states.back().state(), wire::SUPERVISOR_STATE_LEVITATING);
  std::cout << "supervisor SIGKILLed at plant seq " << killed_at << "; guard at " << l.guard
            << ", OFF at " << l.off << "; the recording holds " << rec.plant.seq.front() << ".."
            << rec.plant.seq.back() << "\n";
}

// A recorder process killed while the rig levitates: with recording_required the supervisor
// latches "recording failed" naming the recorder once its status is overdue, and lands the rig;
// what the killed recorder wrote is recoverable.
TEST_P(FaultMatrix, SigkillOfTheRecorderProcessWithRecordingRequiredTripsAndLands) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  recorder_process_ = true;
  {
    std::ifstream in(source_file(supervisor_config_));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string from = "recording_required: false";
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, from.size(), "recording_required: true ");
    const fs::path required = work_dir_ / "supervisor-recording-required.yaml";
    std::ofstream(required) << text;
    supervisor_config_ = required.string();
  }
  levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  const std::string file = observer_->state().recording_path().to_string();
  ASSERT_FALSE(file.empty());
  const std::uint64_t killed_at = observer_->last_seq();
  kill_and_reap("recorder");
  expect_trip(wire::TRIP_RECORDING_FAILED, "recorder");
  const std::string text = wait_for_event(wire::EVENT_RECORDING_FAILED, "recorder", "lost");
  std::cout << "event: " << text << "\n";
  EXPECT_TRUE(wait_for_landing_after(killed_at, 60)) << "the rig never landed";
  EXPECT_NE(observer_->state().recording_error().to_string().find("lost"), std::string::npos)
      << observer_->state().recording_error().to_string();
  // Landed by the supervisor (a trip's LAND), not by the guard: the supervisor is alive.
  EXPECT_EQ(first_after(killed_at, wire::PLANT_MODE_FALLBACK), 0u) << "the guard had to land it";
  for (const char* name : {"plant_server", "servo", "pd", "supervisor"}) expect_running(name);

  const fs::path recovered = work_dir_ / "recovered.mcap";
  const CommandResult r = run_command(
      {binary("maglev-review"), "recover", (work_dir_ / file).string(), recovered.string()},
      work_dir_.string(), 120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const review::Recording rec = review::load_recording(recovered.string());
  ASSERT_GT(rec.plant.size(), 0u);
  EXPECT_EQ(rec.plant.seq.front(), 0u);
  EXPECT_EQ(rec.missing_samples, 0u);
  EXPECT_EQ(rec.seq_gaps, 0u);
}

// Without a plant nothing can land anything here (the simulated ball goes with the process; a
// real rig's I/O board lands or cuts on its own watchdog, plant_server/RIG_PROTOCOL.md): the
// supervisor must notice, trip naming the plant, and the rest of the rig must stay up.
TEST_P(FaultMatrix, SigkillOfThePlantTripsPlantStaleAndEveryOtherProcessStaysUp) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  kill_and_reap("plant_server");
  expect_trip(wire::TRIP_PLANT_STALE, "plant");
  EXPECT_NE(observer_->state().state(), wire::SUPERVISOR_STATE_LEVITATING);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  // Should a Fast DDS thread of a controller die of the plant's death anyway (with
  // --peer-isolation off, a plant killed inside its data-sharing write, holding the controller's
  // notification mutex, does that), the controller has nothing left to answer and by design
  // leaves with exit 3 and one log line (transport/thread_guard.h); anything else is a failure.
  for (const char* name : {"servo", "pd"}) {
    Process& p = process(name);
    if (p.running()) continue;
    EXPECT_EQ(p.wait(1), 3) << name << " died:\n" << p.log();
    EXPECT_NE(p.log().find("a DDS thread died"), std::string::npos) << p.log();
    std::cout << name << " left with its dead sample reader (exit 3)\n";
  }
  expect_running("supervisor");
  const fs::path path = stop_and_get_recording();
  expect_complete_recording(path, before);
}

// ---- SIGSTOP ------------------------------------------------------------------------------

// 0.3 s is below every timeout the rig has (controller lost 0.5 s, lockstep/paced answer wait
// 0.5 s here, the plant's heartbeat timeout 1 s): the rig must ride it out without a trip.
constexpr double kShortStopS = 0.3;
// 5 s is beyond all of them, and beyond the DDS participant lease (2 s, deploy/profiles).
constexpr double kLongStopS = 5.0;

TEST_P(FaultMatrix, ShortSigstopOfTheActiveControllerIsRiddenOut) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  stop_for("servo", kShortStopS);
  give_the_timeouts_time();
  expect_flies_on(before);
  expect_no_trips();
  land_on_request();
  stop_and_expect_complete_recording();
}

TEST_P(FaultMatrix, LongSigstopOfTheActiveControllerTripsNamingItAndLands) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  stop_for("servo", kLongStopS);
  expect_hold_then_guard_landing(before);
  expect_trip(wire::TRIP_CONTROLLER_LOST, "servo");
  // Resumed, the controller answers again, but nothing may make the landed plant levitate.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  expect_stays_off(landing_after(before).off);
  expect_running("servo");
  expect_running("plant_server");
  stop_and_expect_complete_recording();
}

TEST_P(FaultMatrix, ShortSigstopOfTheStandbyControllerIsRiddenOut) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  stop_for("pd", kShortStopS);
  give_the_timeouts_time();
  expect_flies_on(before);
  expect_no_trips();
  land_on_request();
  stop_and_expect_complete_recording();
}

// The standby is lost for a while (no trip: it drives nothing), then comes back and is usable:
// a switch to it is accepted and flies.
TEST_P(FaultMatrix, LongSigstopOfTheStandbyControllerTripsNothingAndItIsUsableAgain) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  stop_for("pd", kLongStopS);
  expect_flies_on(before);
  expect_no_trips();
  // Its peers dropped it past the participant lease; the resumed process re-announces its
  // endpoints so that none of them is left without its statuses (transport/stall_watch.h).
  EXPECT_TRUE(
      wait_until([&] { return process("pd").log().find("re-announced") != std::string::npos; }, 10))
      << "pd never re-announced its endpoints after its stop";
  {
    std::istringstream log(process("pd").log());
    for (std::string line; std::getline(log, line);) {
      if (line.find("did not run") != std::string::npos ||
          line.find("re-announced") != std::string::npos) {
        std::cout << "pd: " << line << "\n";
      }
    }
  }
  activate_when_live("pd", kPd);
  ASSERT_FALSE(HasFatalFailure());
  expect_flies_on(observer_->last_seq(), kPd);
  expect_no_trips();
  land_on_request();
  stop_and_expect_complete_recording();
}

TEST_P(FaultMatrix, ShortSigstopOfTheSupervisorIsRiddenOut) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  stop_for("supervisor", kShortStopS);
  give_the_timeouts_time();
  expect_flies_on(before);
  expect_no_trips();
  land_on_request();
  stop_and_expect_complete_recording();
}

// The plant lands the ball when the heartbeat stops; the resumed supervisor finds a landed plant,
// must not wake it, and names itself: "supervisor stalled", before any buffered input can judge a
// peer "stale" or "lost" on its own stale clock.
TEST_P(FaultMatrix, LongSigstopOfTheSupervisorLandsTheBallUnderTheGuard) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  const std::uint64_t stopped_at = observer_->last_seq();
  stop_for("supervisor", kLongStopS);
  const std::uint64_t resumed_at = observer_->last_seq();
  const Landing l = expect_guard_landing(before);
  EXPECT_EQ(l.first_hold, 0u) << "held ticks: the controllers were alive";
  ASSERT_TRUE(
      wait_until([&] { return observer_->state().state() == wire::SUPERVISOR_STATE_IDLE; }, 20))
      << describe_trips();
  expect_trip(wire::TRIP_SUPERVISOR_STALLED, "supervisor");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  expect_stays_off(l.off);
  std::cout << "after its resume the supervisor latched: " << describe_trips() << "\n";
  expect_running("plant_server");
  expect_running("servo");
  expect_running("pd");
  // Stopped past the 2 s participant lease (deploy/profiles/local.xml), the supervisor's
  // readers were dropped by the plant's writers and the ticks meanwhile never reached its
  // recorder: gaps inside the stop, counted in the file. Usually one; under load sometimes a
  // second of a few batches within the stop, lost on the way while the stopped reader could not
  // ask for them again (1 run in 10 under two busy loops: 49200..49399 missing, 49400..49499
  // received, then nothing until the resume). (The recorder as a process of its own, issue
  // "fault isolation" item 3, keeps them.)
  const std::uint64_t seen = observer_->last_seq();
  const review::Recording rec = review::load_recording(stop_and_get_recording().string());
  EXPECT_FALSE(rec.recovered);
  ASSERT_GT(rec.plant.size(), 0u);
  EXPECT_EQ(rec.plant.seq.front(), 0u);
  EXPECT_GE(rec.plant.seq.back(), seen);
  EXPECT_LE(rec.seq_gaps, 2u);
  // A trace batch is 100 ticks; the observer's last seq at the stop may lead the supervisor's by a
  // few of them, and rediscovery after the resume takes up to the 20000 ticks allowed below.
  const std::uint64_t first_allowed = stopped_at > 1000 ? stopped_at - 1000 : 0;
  for (std::size_t i = 1; i < rec.plant.size(); ++i) {
    const std::uint64_t a = rec.plant.seq[i - 1], b = rec.plant.seq[i];
    if (b == a + 1) continue;
    EXPECT_TRUE(a + 1 >= first_allowed && b <= resumed_at + 20000)
        << "a gap outside the stop: " << a << " to " << b << " (stopped at " << stopped_at
        << ", resumed at " << resumed_at << ")";
  }
  EXPECT_EQ(rec.duplicate_samples, 0u);
  EXPECT_LT(rec.missing_samples, resumed_at - stopped_at + 20000)
      << "more lost than the ticks of the stop (" << stopped_at << " to " << resumed_at << ")";
  std::cout << "supervisor stopped " << kLongStopS << " s: " << rec.missing_samples << " ticks of "
            << resumed_at - stopped_at << " not recorded, " << rec.seq_gaps << " gap(s)\n";
}

// ---- restart under the same id --------------------------------------------------------------

// The active controller hangs (SIGSTOP: its process and DDS participant stay); a new process with
// the same id replaces it. The hung one is lost, the ball lands, and after a reset the new one
// arms and levitates. The hung one is killed at the end, still stopped (two live processes with
// one id are a case of their own).
TEST_P(FaultMatrix, AControllerRestartedUnderTheIdOfAStoppedOneArmsAndLevitates) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  Process& hung = process("servo");
  hung.signal(SIGSTOP);
  struct KillHung {  // never SIGCONT: the two would be live at once
    Process& p;
    ~KillHung() {
      p.signal(SIGKILL);
      p.wait(10);
    }
  } kill_hung{hung};
  expect_hold_then_guard_landing(before);
  expect_trip(wire::TRIP_CONTROLLER_LOST, "servo");
  ASSERT_TRUE(
      wait_until([&] { return observer_->state().state() == wire::SUPERVISOR_STATE_IDLE; }, 20))
      << describe_trips();
  const std::uint64_t landed = observer_->last_seq();

  processes_["servo (restarted)"] = std::make_unique<Process>(
      "servo (restarted)",
      std::vector<std::string>{binary("controller_node"), "--config",
                               source_file("config/controllers/ball_servo.yaml"), "--rig", rig_},
      work_dir_.string(), (work_dir_ / "servo-restarted.log").string());
  const CommandResult reset = ctl({"reset"});
  ASSERT_EQ(reset.exit_code, 0) << reset.output;
  arm();
  ASSERT_FALSE(HasFatalFailure());
  const CommandResult lev = ctl({"levitate"});
  ASSERT_EQ(lev.exit_code, 0) << lev.output;
  ASSERT_TRUE(wait_for_mode_after(landed, wire::PLANT_MODE_LEVITATE, 30));
  const std::uint64_t relev = first_after(landed, wire::PLANT_MODE_LEVITATE);
  ASSERT_TRUE(wait_for_seq(relev + kSettleTicks));
  expect_flies_on(relev + kSettleTicks);
  expect_no_trips();

  // Killed while stopped, with whatever it held: the new one flies on.
  const std::uint64_t killed = observer_->last_seq();
  hung.signal(SIGKILL);
  EXPECT_GE(hung.wait(10), 0);
  expect_flies_on(killed);
  expect_no_trips();
  expect_running("plant_server");
  land_on_request();
  stop_and_expect_complete_recording();
}

// ---- stale shared memory ------------------------------------------------------------------

// Every process of a levitating run SIGKILLed leaves its Fast DDS files in /dev/shm. A fresh run
// on the same domain must levitate anyway, and deploy/shm-clean.sh must remove exactly the stale
// files while that run flies on.
TEST_P(FaultMatrix, StaleSharedMemoryOfAKilledRunNeitherStopsTheNextRunNorSurvivesShmClean) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  const std::vector<std::string> run{"supervisor", "plant_server", "servo", "pd"};
  std::set<std::string> killed_files;
  for (const auto& name : run) killed_files.merge(shm_files_of(process(name).pid()));
  for (const auto& name : run) process(name).signal(SIGKILL);
  for (const auto& name : run) process(name).wait(10);
  std::set<std::string> stale;
  for (const auto& f : killed_files) {
    if (fs::exists(f)) stale.insert(f);
  }
  ASSERT_FALSE(stale.empty()) << "the killed run left nothing in /dev/shm to test with ("
                              << killed_files.size() << " files mapped before the kill)";
  std::cout << stale.size() << " of " << killed_files.size()
            << " /dev/shm files of the killed run left behind\n";

  // The fresh run: same domain, same directory, a recording of its own.
  fs::rename(work_dir_ / "recordings", work_dir_ / "recordings-killed-run");
  processes_.clear();
  observer_ = std::make_unique<Observer>(*participant_);
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  expect_flies_on(before);

  std::set<std::string> live_files;
  for (const auto& name : run) live_files.merge(shm_files_of(process(name).pid()));
  const CommandResult clean =
      run_command({"/bin/bash", source_file("deploy/shm-clean.sh")}, work_dir_.string(), 60);
  EXPECT_EQ(clean.exit_code, 0) << clean.output;
  std::cout << clean.output;
  for (const auto& f : stale) {
    // A file of the killed run that a fresh process maps again is in use, not stale.
    if (live_files.count(f) == 0) {
      EXPECT_FALSE(fs::exists(f)) << f << " survived shm-clean";
    }
  }
  for (const auto& f : live_files) EXPECT_TRUE(fs::exists(f)) << f << " of a live process removed";
  expect_flies_on(observer_->last_seq());
  expect_no_trips();
  land_on_request();
  stop_and_expect_complete_recording();
}

// ---- duplicate controller id --------------------------------------------------------------

// A second "servo" started by mistake while the first flies the ball: it yields before it ever
// answers (exit 4, naming the holder), the supervisor names both and keeps the first.
TEST_P(FaultMatrix, ASecondControllerWithAnIdInUseIsRefusedNamingBothAndTheFirstKept) {
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  Process& second = start_controller("servo (second)", "config/controllers/ball_servo.yaml");
  EXPECT_EQ(second.wait(60), 4) << second.log();
  const std::string first_origin = origin_of(process("servo"));
  EXPECT_NE(second.log().find("already in use by the process at " + first_origin),
            std::string::npos)
      << second.log();
  const std::string event = wait_for_event(wire::EVENT_DUPLICATE_CONTROLLER, "servo");
  EXPECT_NE(event.find("refused the process at " + origin_of(second)), std::string::npos) << event;
  EXPECT_NE(event.find("keeping the one at " + first_origin), std::string::npos) << event;
  expect_flies_on(before);
  expect_no_trips();
  expect_running("servo");
  land_on_request();
  stop_and_expect_complete_recording();
}

// The standby "pd" stopped past the lost timeout and replaced by a new process: the supervisor
// announces the new one; when the old one resumes it answers nothing, finds its claim lapsed
// and yields (exit 4); the new one can take over the coils.
TEST_P(FaultMatrix, AStoppedControllerReplacedUnderItsIdYieldsWhenItResumes) {
  if (skip_paced_in_short_form()) GTEST_SKIP() << "paced: long form only";
  const std::uint64_t before = levitate_and_settle();
  ASSERT_FALSE(HasFatalFailure());
  Process& old_pd = process("pd");
  old_pd.signal(SIGSTOP);
  struct ResumeOld {  // a failed assertion must not leave it stopped for the teardown
    Process& p;
    ~ResumeOld() { p.signal(SIGCONT); }
  } resume_old{old_pd};
  give_the_timeouts_time();
  Process& new_pd = start_controller("pd (new)", "config/controllers/ball_pd.yaml");
  wait_for_event(wire::EVENT_INFO, "pd", "now the process at " + origin_of(new_pd));
  old_pd.signal(SIGCONT);
  EXPECT_EQ(old_pd.wait(60), 4) << old_pd.log();
  EXPECT_NE(old_pd.log().find("already in use by the process at " + origin_of(new_pd)),
            std::string::npos)
      << old_pd.log();
  expect_running("pd (new)");
  expect_flies_on(before);
  expect_no_trips();
  activate_when_live("pd", kPd);
  expect_flies_on(observer_->last_seq(), kPd);
  expect_no_trips();
  land_on_request();
  stop_and_expect_complete_recording();
}

INSTANTIATE_TEST_SUITE_P(Modes, FaultMatrix, ::testing::Values("lockstep", "paced"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
}  // namespace maglev::testing
