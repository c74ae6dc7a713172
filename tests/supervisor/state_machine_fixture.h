// Synthetic rig for state-machine tests: a plant that publishes samples at 10 kHz
// plant time, controllers that report status, and a wall clock that advances with them.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "supervisor/state_machine.h"

namespace maglev::supervisor::test {

inline constexpr std::int64_t kTickNs = 100'000;  // Ts = 100 µs
inline constexpr double kOperatingGapM = 8e-3;
inline constexpr double kSupportGapM = 16e-3;
inline constexpr double kCurrentMaxA = 2.0;

/// Test config: default controller "pd", optional backup "servo", default thresholds.
SupervisorConfig test_config(bool with_backup = false);

/// What the synthetic plant reports on each tick.
struct PlantOutput {
  std::uint32_t mode = msg::PLANT_MODE_OFF;
  std::uint32_t flags = msg::SAMPLE_FLAG_LANDED;
  double gap_m = kSupportGapM;
  double reference_m = kSupportGapM;
  double current_a = 0.0;
  std::uint32_t active_key = 0;
};

/// A StateMachine driven by a synthetic plant and controllers. Controllers listed in
/// `alive` report a status every 100 ms of wall time; the wall clock advances by one
/// tick per sample, so plant and wall time run together as on a real-time rig.
/// When the fixture's controllers ("rig-pc:<id>") claimed their ids: a minute before the test.
inline constexpr std::int64_t kFixtureClaimSinceNs = 1'700'000'000'000'000'000 - 60'000'000'000;

class StateMachineTest : public ::testing::Test {
 protected:
  void SetUp() override { reset_machine(test_config()); }
  void reset_machine(const SupervisorConfig& config);

  /// Feeds `n` samples of `out` (with the wall clock and the statuses advancing).
  void run_ticks(int n, PlantOutput out);
  void run_ticks(int n) { run_ticks(n, plant_); }
  /// The next tick's single-channel sample of `out` (wall clock and statuses advance);
  /// a test may change it, e.g. to more channels, before feed().
  msg::PlantSample next_sample(const PlantOutput& out);
  /// Gives `s` to the machine (and the 10 ms timer when due).
  void feed(const msg::PlantSample& s);
  /// Advances wall time without plant samples (statuses continue), calling on_timer.
  void run_wall(double seconds);
  /// Sends a request; returns the reply event (OPERATOR_ACTION or REQUEST_REJECTED).
  msg::SupervisorEvent request(std::uint32_t action, const std::string& argument = {},
                               double value = 0.0, const std::string& text = {});
  void status(const std::string& id, bool tracking = true, bool shadow_ok = true);

  /// IDLE with the plant landed and OFF, controllers reporting.
  void bring_to_idle();
  void bring_to_armed();
  /// LEVITATING with the reference at the operating gap (ramp finished).
  void bring_to_levitating();

  std::vector<msg::SupervisorEvent> events_of(std::uint32_t kind) const;
  const msg::SupervisorEvent* last_event(std::uint32_t kind) const;
  bool has_trip(std::uint32_t cause, const std::string& subject) const;

  std::unique_ptr<StateMachine> sm_;
  std::vector<msg::SupervisorEvent> events_;  // everything emitted, in order
  std::vector<msg::SupervisorDirective> directives_;
  std::vector<std::string> alive_ = {"pd", "servo"};
  std::vector<std::string> not_tracking_;
  std::vector<std::string> not_ok_;
  std::vector<std::string> faulted_;
  std::uint32_t status_channels_ =
      1;  ///< channel_count every status reports  ///< alive, but reporting CONTROLLER_STATE_FAULT
  PlantOutput plant_;
  std::uint64_t seq_ = 1000;
  std::int64_t wall_ns_ = 1'700'000'000'000'000'000;
  std::int64_t last_status_ns_ = 0;
  std::uint64_t request_id_ = 0;
  std::string requester_role_;  // with Security, the role of the requests' identity

 private:
  void collect();
  void statuses_if_due();
};

}  // namespace maglev::supervisor::test
