// A whole rig on one machine for a test: supervisor, plant_server (lockstep or paced) and
// controller_nodes as real processes over real DDS, plus an observer participant in
// the test process that sees every plant tick and every supervisor message.
#pragma once

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "process.h"
#include "transport/dds_reader.h"
#include "transport/wire_types.h"

namespace maglev::testing {

/// The test's view of the rig: all plant ticks (from the lossless plant/trace), the
/// latest supervisor state and all supervisor events, collected on DDS listener threads.
class Observer {
 public:
  explicit Observer(transport::Participant& participant);
  /// Starts collecting plant/trace.
  void watch_plant(transport::Participant& participant);

  struct Tick {
    std::uint64_t seq;
    double gap_m, reference_m, voltage_v;
    std::uint32_t active_key, plant_mode, flags;
    /// Largest |gap − reference| over all channels [m].
    double worst_error_m = 0.0;
    /// The scenario's force on the last channel, NaN when the trace carries no scenario [N].
    double last_channel_force_n = 0.0;
  };
  std::vector<Tick> ticks() const;
  std::size_t tick_count() const;
  std::uint64_t last_seq() const;
  transport::wire::SupervisorState state() const;
  std::vector<transport::wire::SupervisorEvent> events() const;

 private:
  mutable std::mutex mutex_;
  std::vector<Tick> ticks_;
  transport::wire::SupervisorState state_;
  std::vector<transport::wire::SupervisorEvent> events_;
  std::unique_ptr<transport::Reader<transport::wire::SupervisorStatePubSubType>> state_reader_;
  std::unique_ptr<transport::Reader<transport::wire::SupervisorEventPubSubType>> event_reader_;
  std::unique_ptr<transport::Reader<transport::wire::PlantTracePubSubType>> trace_;
};

class SystemTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;

  /// The supervisor; with recorder_process_ maglev-recorder first ("recorder").
  void start_supervisor();
  void start_recorder();
  std::string supervisor_config_path() const;
  void start_plant();
  Process& start_controller(const std::string& id, const std::string& yaml);
  /// With secure_, `argv` run under the DDS Security identity `identity` of pki_.
  std::vector<std::string> as(const std::string& identity, std::vector<std::string> argv) const;
  /// `supervisor ctl ARGS...`; returns the exit code and output.
  CommandResult ctl(const std::vector<std::string>& args, double timeout_s = 40);
  /// Retries `ctl arm` until accepted (processes need a moment to discover each other).
  void arm();
  /// Retries `ctl activate id` until accepted (a new or resumed controller needs a moment to be
  /// live and tracking); false after timeout_s, with the supervisor's last answer in `answer`.
  bool activate_when_accepted(const std::string& id, double timeout_s, std::string* answer);
  /// Waits (wall clock, bounded) until `done()` or fails the test.
  template <class Predicate>
  bool wait_until(Predicate done, double timeout_s);
  /// Waits (wall clock, bounded) for the first tick in PLANT_MODE_LEVITATE and returns its
  /// seq; fails the test and returns 0 if none came.
  std::uint64_t wait_for_levitation(double timeout_s);
  /// Supervisor, plant and one controller (the rig's default) up, armed and levitating; returns
  /// the first LEVITATE tick, or 0 (with the test failed) when any of it did not happen.
  std::uint64_t levitate_with(const std::string& controller_id, const std::string& yaml);
  /// Stops the supervisor (and a recorder process) cleanly so the recording is closed; returns
  /// the file.
  std::filesystem::path stop_and_get_recording();
  /// The newest .mcap in the recordings directory, as it is (empty path if none).
  std::filesystem::path newest_recording() const;
  std::string logs() const;

  /// Which rig the test runs; derived fixtures set these before SetUp() (in their constructor).
  std::string rig_ = "ball";
  std::string supervisor_config_ = "config/supervisor/ball.yaml";
  std::vector<std::string> plant_extra_args_;
  std::vector<std::string> supervisor_extra_args_;  ///< appended to `supervisor run`
  /// Extra controller_node arguments by controller id (e.g. {"pd", {"--loop-channel", "dds"}}).
  std::map<std::string, std::vector<std::string>> controller_extra_args_;
  /// Record with maglev-recorder (`supervisor run --recorder process`), not in the supervisor.
  bool recorder_process_ = false;
  /// plant_server --mode: "lockstep" (deterministic) or "paced" (real-time ticks that wait for
  /// their answers).
  std::string plant_mode_ = "lockstep";
  /// DDS Security (derived fixtures set it before SetUp()): SetUp makes a lab PKI in pki_ and
  /// every process runs under its own identity (the supervisor, "plant", each controller by its
  /// id, ctl as ctl_identity_, the test's participant as "observer", a viewer).
  bool secure_ = false;
  std::filesystem::path pki_;
  std::string ctl_identity_ = "operator";
  int domain_ = 0;
  std::filesystem::path work_dir_;
  std::map<std::string, std::unique_ptr<Process>> processes_;
  std::unique_ptr<transport::Participant> participant_;
  std::unique_ptr<Observer> observer_;
};

template <class Predicate>
bool SystemTest::wait_until(Predicate done, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

/// Absolute path of a binary in build/bin and of a file in the source tree.
std::string binary(const std::string& name);
std::string source_file(const std::string& relative);

}  // namespace maglev::testing
