// The walking skeleton end to end: separate processes over real Fast DDS in lockstep
// mode (deterministic on a loaded machine). Levitation and hold, an exact live switch,
// SIGKILL of the active controller, and a recording with every plant seq.
#include <signal.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <regex>
#include <thread>

#include "config/rig_config.h"
#include "system_fixture.h"
#include "tools/review/recording.h"
#include "transport/mcap/mcap_reader.h"

namespace maglev::testing {
namespace {

namespace wire = transport::wire;

const std::uint32_t kServo = transport::controller_key("servo");
const std::uint32_t kPd = transport::controller_key("pd");

class Loop : public SystemTest {
 protected:
  void start_all() {
    start_supervisor();
    ASSERT_TRUE(wait_until([&] { return observer_->state().heartbeat() > 0; }, 20))
        << "no supervisor heartbeat";
    start_plant();
    start_controller("servo", "config/controllers/ball_servo.yaml");
    start_controller("pd", "config/controllers/ball_pd.yaml");
    arm();
  }
  /// Levitates under the default controller; returns the first LEVITATE tick.
  std::uint64_t levitate() {
    const CommandResult r = ctl({"levitate"});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return wait_for_levitation(30);
  }
  /// The file through Foxglove's own IDL parser and CDR reader (tests/integration/foxglove):
  /// every channel decodes from the schema stored in the file, and the trace is complete there
  /// too. Skipped (exit 77) where node or the npm registry is missing.
  void expect_foxglove_decodes(const std::filesystem::path& path) {
    const CommandResult foxglove =
        run_command({"/bin/sh", source_file("tests/integration/foxglove/run_decode.sh"),
                     source_file("tests/integration/foxglove"),
                     std::string(MAGLEV_FOXGLOVE_WORK_DIR), path.string()},
                    work_dir_.string(), 180);
    if (foxglove.exit_code == 77) {
      std::cout << "Foxglove decode check skipped: " << foxglove.output;
    } else {
      EXPECT_EQ(foxglove.exit_code, 0) << foxglove.output;
      std::cout << foxglove.output;
    }
  }
  /// Waits until a tick after `seq` reports the plant OFF (landed and de-energised).
  bool wait_for_landing_after(std::uint64_t seq, double timeout_s) {
    return wait_until(
        [&] {
          const auto ticks = observer_->ticks();
          return !ticks.empty() && ticks.back().seq > seq &&
                 ticks.back().plant_mode == wire::PLANT_MODE_OFF;
        },
        timeout_s);
  }
  bool wait_for_seq(std::uint64_t seq, double timeout_s = 120) {
    return wait_until([&] { return observer_->last_seq() >= seq; }, timeout_s);
  }
  static const Observer::Tick* find(const std::vector<Observer::Tick>& ticks, std::uint64_t seq) {
    if (ticks.empty() || seq < ticks.front().seq) return nullptr;
    const std::size_t i = seq - ticks.front().seq;
    return i < ticks.size() && ticks[i].seq == seq ? &ticks[i] : nullptr;
  }
};

TEST_F(Loop, LevitatesHoldsSwitchesExactlyAndRecordsEverySample) {
  start_all();
  const std::uint64_t lev = levitate();
  // 1.4 mm ramp at 4 mm/s, then settle: 1.5 s; then hold for 2 s of plant time.
  const std::uint64_t hold_from = lev + 15000, hold_to = hold_from + 20000;
  ASSERT_TRUE(wait_for_seq(hold_to));
  {
    const auto ticks = observer_->ticks();
    double worst = 0.0;
    for (std::uint64_t k = hold_from; k <= hold_to; ++k) {
      const auto* t = find(ticks, k);
      ASSERT_NE(t, nullptr) << "tick " << k << " missing from plant/trace";
      ASSERT_EQ(t->plant_mode, wire::PLANT_MODE_LEVITATE);
      ASSERT_FALSE(t->flags & wire::SAMPLE_FLAG_HOLDING) << "deadline miss at " << k;
      worst = std::max(worst, std::abs(t->gap_m - t->reference_m) / t->reference_m);
    }
    EXPECT_LT(worst, 0.01) << "gap error over 2 s of levitation";
    EXPECT_NEAR(find(ticks, hold_to)->reference_m, 1.6e-3, 1e-9);
  }

  // Live switch servo -> pd at the seq the supervisor announces.
  const CommandResult r = ctl({"activate", "pd"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::uint64_t announced = 0;
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& e : observer_->events()) {
          std::smatch m;
          const std::string text = e.text().to_string();
          if (e.kind() == wire::EVENT_SWITCH &&
              std::regex_search(text, m, std::regex("seq[ =]*([0-9]+)"))) {
            announced = std::stoull(m[1]);
            return true;
          }
        }
        return false;
      },
      10));
  ASSERT_TRUE(wait_for_seq(announced + 5000));
  const auto ticks = observer_->ticks();
  std::uint64_t first_pd = 0;
  for (const auto& t : ticks) {
    if (t.active_key == kPd) {
      first_pd = t.seq;
      break;
    }
  }
  EXPECT_EQ(first_pd, announced) << "the plant switched at a different tick than announced";
  const auto* before = find(ticks, announced - 1);
  const auto* at = find(ticks, announced);
  ASSERT_NE(before, nullptr);
  ASSERT_NE(at, nullptr);
  EXPECT_EQ(before->active_key, kServo);
  for (std::uint64_t k = announced - 100; k <= announced + 5000; ++k) {
    const auto* t = find(ticks, k);
    ASSERT_NE(t, nullptr) << "skipped tick " << k;
    ASSERT_FALSE(t->flags & wire::SAMPLE_FLAG_HOLDING) << "deadline miss at " << k;
  }
  EXPECT_LT(std::abs(at->voltage_v - before->voltage_v), 0.01 * 60.0) << "bump at the switch";
  EXPECT_LT(std::abs(find(ticks, announced + 5000)->gap_m - 1.6e-3), 0.01 * 1.6e-3);

  ASSERT_EQ(ctl({"land"}).exit_code, 0);
  ASSERT_EQ(ctl({"wait", "idle", "--timeout", "60"}, 70).exit_code, 0);
  const std::uint64_t seen = observer_->last_seq();
  const auto path = stop_and_get_recording();
  ASSERT_FALSE(path.empty()) << "no recording written";
  const review::Recording rec = review::load_recording(path.string());
  EXPECT_FALSE(rec.recovered);
  ASSERT_GT(rec.plant.size(), 0u);
  EXPECT_EQ(rec.plant.seq.front(), 0u) << "the recording misses the first ticks";
  EXPECT_EQ(rec.missing_samples, 0u);
  EXPECT_EQ(rec.seq_gaps, 0u);
  EXPECT_EQ(rec.duplicate_samples, 0u);
  EXPECT_GE(rec.plant.seq.back(), seen);
  EXPECT_EQ(rec.plant.size(), rec.plant.seq.back() - rec.plant.seq.front() + 1);
  EXPECT_TRUE(rec.info.has_value());

  expect_foxglove_decodes(path);
}

TEST_F(Loop, SigkillOfTheActiveControllerHoldsThenLandsAndTripsNamingIt) {
  const config::RigConfig rig = config::load_rig(source_file("config/rigs/ball.yaml"));
  const int hold_ticks = rig.guard.hold_ticks;
  start_all();
  const std::uint64_t lev = levitate();
  ASSERT_TRUE(wait_for_seq(lev + 15000));
  const std::uint64_t killed_after = observer_->last_seq();
  processes_.at("servo")->signal(SIGKILL);

  ASSERT_TRUE(wait_for_landing_after(killed_after, 120)) << "the plant never landed";
  const auto ticks = observer_->ticks();
  std::uint64_t first_hold = 0, guard = 0, off = 0;
  for (const auto& t : ticks) {
    if (t.seq <= killed_after) continue;
    if (!first_hold && (t.flags & wire::SAMPLE_FLAG_HOLDING)) first_hold = t.seq;
    if (!guard && t.plant_mode == wire::PLANT_MODE_FALLBACK) guard = t.seq;
    if (guard && !off && t.plant_mode == wire::PLANT_MODE_OFF) off = t.seq;
  }
  ASSERT_NE(first_hold, 0u);
  ASSERT_NE(guard, 0u) << "the plant guard never took over";
  // Misses 1 … hold_ticks−1 hold the last voltage; miss hold_ticks hands over to the guard.
  // Rarely the kill leaves a lock of the plant's shared memory held by the dead process and a
  // Fast DDS thread of the plant dies of it (plant_server/dds_thread_guard.h); if that thread
  // also delivered the supervisor's heartbeat, the guard takes over earlier, on the lost
  // heartbeat, and never later.
  const bool dds_thread_died =
      processes_.at("plant_server")->log().find("a DDS thread died") != std::string::npos;
  if (dds_thread_died) {
    std::cout << "plant_server lost a DDS thread to the kill; its guard took over after "
              << guard - first_hold << " held ticks\n";
    EXPECT_LE(guard - first_hold, static_cast<std::uint64_t>(hold_ticks - 1));
  } else {
    EXPECT_EQ(guard - first_hold, static_cast<std::uint64_t>(hold_ticks - 1));
  }
  const double held = find(ticks, first_hold)->voltage_v;
  for (std::uint64_t k = first_hold; k < guard; ++k) {
    EXPECT_EQ(find(ticks, k)->voltage_v, held) << "not a zero-order hold at " << k;
    // The supervisor may already have asked for a landing (its status timeout can be shorter
    // than the plant's hold), but the lost controller's last voltage is held either way.
    const auto mode = find(ticks, k)->plant_mode;
    EXPECT_TRUE(mode == wire::PLANT_MODE_LEVITATE || mode == wire::PLANT_MODE_LAND)
        << "mode " << mode;
  }
  // Landing: 1.4 mm + overshoot at the rig's landing rate, then 10 ms on the support.
  const double landing_s =
      (rig.ball.support_gap_m + 2e-4 - rig.ball.operating_gap_m) / rig.guard.landing_rate_m_s;
  EXPECT_LE(off - guard, static_cast<std::uint64_t>((landing_s + 0.1) / rig.sample_period_s));
  EXPECT_TRUE(find(ticks, off)->flags & wire::SAMPLE_FLAG_LANDED);
  EXPECT_EQ(find(ticks, off)->voltage_v, 0.0);

  ASSERT_TRUE(wait_until(
      [&] {
        const wire::SupervisorState state = observer_->state();
        for (const auto& trip : state.latched_trips()) {
          if (trip.cause() == wire::TRIP_CONTROLLER_LOST && trip.subject() == "servo") return true;
        }
        return false;
      },
      20))
      << "no latched 'controller lost' trip naming servo; state " << observer_->state().state()
      << ", " << observer_->state().latched_trips().size() << " trip(s), heartbeat "
      << observer_->state().heartbeat();
  bool event = false;
  for (const auto& e : observer_->events()) {
    event = event || (e.kind() == wire::EVENT_TRIP && e.trip_cause() == wire::TRIP_CONTROLLER_LOST);
  }
  EXPECT_TRUE(event);
}

// A supervisor crash must neither drop the ball (the plant's guard lands it when the heartbeat
// stops) nor the recording: the recorder flushes its chunk at least every 50 ms, so the file it
// leaves behind, without summary or footer, holds all but the last ~100 ms, and
// `maglev-review recover` turns it into a complete, indexed file that Foxglove's readers open.
TEST_F(Loop, SigkillOfTheSupervisorLandsTheBallAndLeavesARecoverableRecording) {
  start_all();
  const std::uint64_t lev = levitate();
  ASSERT_TRUE(wait_for_seq(lev + 10000));
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t s0 = observer_->last_seq();
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const std::uint64_t s1 = observer_->last_seq();
  const double ticks_per_s =
      static_cast<double>(s1 - s0) /
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::uint64_t killed_at = observer_->last_seq();
  processes_.at("supervisor")->signal(SIGKILL);
  processes_.at("supervisor")->wait(10);

  ASSERT_TRUE(wait_for_landing_after(killed_at, 60))
      << "the plant did not land after losing its supervisor\n"
      << logs();
  EXPECT_TRUE(processes_.at("plant_server")->running());

  const std::filesystem::path crashed = newest_recording();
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
  EXPECT_LE(lost_s, 0.1);

  expect_foxglove_decodes(recovered);
}

// plant_server --sample-writer thread: the loop hands each sample to a writer thread of its own
// (the isolation option of plant_server/plant_node.h). Same levitation, no tick lost, a complete
// recording.
TEST_F(Loop, WithItsOwnSampleWriterThreadThePlantLevitatesAndRecordsEverySeq) {
  plant_extra_args_ = {"--sample-writer", "thread"};
  start_all();
  const std::uint64_t lev = levitate();
  ASSERT_TRUE(wait_for_seq(lev + 8000));
  const auto ticks = observer_->ticks();
  for (std::uint64_t k = lev + 100; k <= lev + 8000; ++k) {
    const auto* t = find(ticks, k);
    ASSERT_NE(t, nullptr) << "skipped tick " << k;
    ASSERT_FALSE(t->flags & wire::SAMPLE_FLAG_HOLDING) << "deadline miss at " << k;
  }
  EXPECT_LT(std::abs(find(ticks, lev + 8000)->gap_m - 1.6e-3), 0.01 * 1.6e-3);
  ASSERT_EQ(ctl({"land"}).exit_code, 0);
  ASSERT_EQ(ctl({"wait", "idle", "--timeout", "60"}, 70).exit_code, 0);
  const std::uint64_t seen = observer_->last_seq();
  const auto path = stop_and_get_recording();
  ASSERT_FALSE(path.empty()) << "no recording written";
  const review::Recording rec = review::load_recording(path.string());
  EXPECT_EQ(rec.plant.seq.front(), 0u);
  EXPECT_EQ(rec.missing_samples, 0u);
  EXPECT_EQ(rec.seq_gaps, 0u);
  EXPECT_GE(rec.plant.seq.back(), seen);
  EXPECT_EQ(processes_.at("plant_server")->log().find("writer thread did not end"),
            std::string::npos);
}

}  // namespace
}  // namespace maglev::testing
