// The whole ball rig up and levitating, and what tests ask of it afterwards: shared by the loop
// tests (test_loop_integration.cpp) and the fault matrix (test_fault_matrix.cpp), so that both
// start, levitate and judge a run the same way.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "system_fixture.h"
#include "tools/review/recording.h"
#include "transport/dds_writer.h"
#include "transport/topics.h"

namespace maglev::testing {

class LoopTest : public SystemTest {
 protected:
  /// Supervisor, plant, "servo" (the default controller) and "pd" (standby), then ARM.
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
  /// Everything up (start_all), levitating, and `settle_ticks` (default: the levitation ramp of
  /// 1.4 mm at 4 mm/s, 3500 ticks, and a little hold) past the first LEVITATE tick; returns the
  /// newest tick seen.
  std::uint64_t levitate_and_settle(std::uint64_t settle_ticks = 5000) {
    start_all();
    if (HasFatalFailure()) return 0;
    const std::uint64_t lev = levitate();
    EXPECT_TRUE(wait_for_seq(lev + settle_ticks)) << "levitation never settled";
    return observer_->last_seq();
  }
  /// Waits until a tick after `seq` reports the plant OFF (landed and de-energised).
  bool wait_for_landing_after(std::uint64_t seq, double timeout_s) {
    return wait_until(
        [&] {
          const auto ticks = observer_->ticks();
          return !ticks.empty() && ticks.back().seq > seq &&
                 ticks.back().plant_mode == transport::wire::PLANT_MODE_OFF;
        },
        timeout_s);
  }
  bool wait_for_seq(std::uint64_t seq, double timeout_s = 120) {
    return wait_until([&] { return observer_->last_seq() >= seq; }, timeout_s);
  }
  static const Observer::Tick* find(const std::vector<Observer::Tick>& ticks, std::uint64_t seq) {
    if (ticks.empty() || seq < ticks.front().seq) return nullptr;
    const std::size_t i = seq - ticks.front().seq;
    if (i < ticks.size() && ticks[i].seq == seq) return &ticks[i];
    // A gap before `seq` (a trace batch the observer missed) shifts the index: search instead.
    const auto it =
        std::lower_bound(ticks.begin(), ticks.end(), seq,
                         [](const Observer::Tick& t, std::uint64_t s) { return t.seq < s; });
    return it != ticks.end() && it->seq == seq ? &*it : nullptr;
  }

  /// Whether the supervisor's state has latched `cause` naming `subject`.
  bool has_trip(std::uint32_t cause, const std::string& subject) const {
    // A copy first: a range-for over a member of the temporary state would read freed memory.
    const transport::wire::SupervisorState state = observer_->state();
    for (const auto& trip : state.latched_trips()) {
      if (trip.cause() == cause && trip.subject() == subject) return true;
    }
    return false;
  }
  bool wait_for_trip(std::uint32_t cause, const std::string& subject, double timeout_s) {
    return wait_until([&] { return has_trip(cause, subject); }, timeout_s);
  }
  /// The latched trips as "cause/subject: detail" lines, for failure messages.
  std::string describe_trips() const {
    const transport::wire::SupervisorState state = observer_->state();
    std::ostringstream out;
    out << "supervisor state " << state.state() << ", heartbeat " << state.heartbeat() << ", "
        << state.latched_trips().size() << " trip(s) latched";
    for (const auto& trip : state.latched_trips()) {
      out << "\n  cause " << trip.cause() << " (" << trip.subject() << ") at plant seq "
          << trip.plant_seq() << ": " << trip.detail();
    }
    return out.str();
  }

  /// A recording closed by a clean supervisor exit: indexed, every plant seq from 0 on without
  /// a gap or a duplicate, up to at least `seen`.
  static void expect_complete_recording(const std::filesystem::path& path, std::uint64_t seen) {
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
  }

  /// `ctl land`, then waits for the supervisor's IDLE.
  void land_on_request() {
    const CommandResult land = ctl({"land"});
    EXPECT_EQ(land.exit_code, 0) << land.output;
    const CommandResult idle = ctl({"wait", "idle", "--timeout", "60"}, 70);
    EXPECT_EQ(idle.exit_code, 0) << idle.output;
  }
  /// Stops the supervisor cleanly and checks that its recording holds every tick seen so far.
  std::filesystem::path stop_and_expect_complete_recording() {
    const std::uint64_t seen = observer_->last_seq();
    const std::filesystem::path path = stop_and_get_recording();
    expect_complete_recording(path, seen);
    return path;
  }

  /// The file through Foxglove's own IDL parser and CDR reader (tests/integration/foxglove):
  /// every channel decodes from the schema stored in the file, and the trace is complete there
  /// too. Skipped (exit 77) where node or the npm registry is missing. With `layout`, that
  /// Foxglove layout's message paths are checked against the file as well.
  void expect_foxglove_decodes(const std::filesystem::path& path,
                               const std::filesystem::path& layout = {}) {
    std::vector<std::string> command = {"/bin/sh",
                                        source_file("tests/integration/foxglove/run_decode.sh"),
                                        source_file("tests/integration/foxglove"),
                                        std::string(MAGLEV_FOXGLOVE_WORK_DIR), path.string()};
    if (!layout.empty()) command.push_back(layout.string());
    const CommandResult foxglove = run_command(command, work_dir_.string(), 180);
    if (foxglove.exit_code == 77) {
      std::cout << "Foxglove decode check skipped: " << foxglove.output;
    } else {
      EXPECT_EQ(foxglove.exit_code, 0) << foxglove.output;
      std::cout << foxglove.output;
    }
  }
};

/// The newest LoopStats the plant published, as a reader of `participant` sees them: what the
/// provenance tests read the plant's refusals from.
class LoopStatsWatch {
 public:
  explicit LoopStatsWatch(transport::Participant& participant)
      : reader_(participant, transport::topics::kPlantStats, transport::QosRole::kStatus,
                [this](const transport::wire::LoopStats& s, const auto&) {
                  std::lock_guard lock(mutex_);
                  latest_ = s;
                }) {}
  transport::wire::LoopStats latest() const {
    std::lock_guard lock(mutex_);
    return latest_;
  }
  /// The participant refused last, as Fast DDS prints a GUID prefix.
  std::string last_refused_origin() const {
    const auto stats = latest();
    transport::PeerOrigin origin{};
    std::copy(stats.last_refused_origin().begin(), stats.last_refused_origin().end(),
              origin.begin());
    return transport::origin_text(origin);
  }

 private:
  mutable std::mutex mutex_;
  transport::wire::LoopStats latest_;
  transport::Reader<transport::wire::LoopStatsPubSubType> reader_;  // last: uses the above
};

/// An intruder answering every plant/sample that `participant` receives, as a controller would,
/// under `key` with `voltage_v`, through `writer`; `answered` counts the answers written.
inline std::unique_ptr<transport::Reader<transport::wire::PlantSamplePubSubType>>
answer_every_sample(transport::Participant& participant,
                    transport::Writer<transport::wire::VoltageCommandPubSubType>& writer,
                    std::uint32_t key, double voltage_v, std::atomic<std::uint64_t>& answered) {
  return std::make_unique<transport::Reader<transport::wire::PlantSamplePubSubType>>(
      participant, transport::topics::kPlantSample, transport::QosRole::kLoop,
      [&writer, key, voltage_v, &answered](const transport::wire::PlantSample& s, const auto&) {
        transport::wire::VoltageCommand c;
        c.controller_key(key);
        c.sample_seq(s.seq());
        c.channel_count(1);
        c.voltage_v()[0] = voltage_v;
        if (writer.write(c)) answered.fetch_add(1);
      });
}

}  // namespace maglev::testing
