// The whole ball rig up and levitating, and what tests ask of it afterwards: shared by the loop
// tests (test_loop_integration.cpp) and the fault matrix (test_fault_matrix.cpp), so that both
// start, levitate and judge a run the same way.
#pragma once

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "system_fixture.h"
#include "tools/review/recording.h"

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
};

}  // namespace maglev::testing
