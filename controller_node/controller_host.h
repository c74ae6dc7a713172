#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "core/controller.h"
#include "core/signals.h"
#include "transport/latency_histogram.h"
#include "transport/seqlock.h"
#include "transport/wire_types.h"

namespace maglev::controller_node {

namespace wire = ::maglev::msg;

/// CONTROLLER_STATE_* of the wire, as the host decides it.
enum class HostState : std::uint32_t {
  kStandby = wire::CONTROLLER_STATE_STANDBY,
  kActive = wire::CONTROLLER_STATE_ACTIVE,
  kFault = wire::CONTROLLER_STATE_FAULT,
};

/// Things the loop saw that deserve a log line; the loop only sets bits, the status thread logs.
enum HostEvent : std::uint32_t {
  kEventSeqGap = 1u << 0,           ///< samples missing on plant/sample
  kEventDuplicate = 1u << 1,        ///< the same seq twice (not answered again)
  kEventPlantRestart = 1u << 2,     ///< seq went backwards: controller reset
  kEventInputNotFinite = 1u << 3,   ///< NaN/Inf in a sample: not computed
  kEventOutputNotFinite = 1u << 4,  ///< the law produced NaN/Inf: command withheld, law reset
  kEventChannelMismatch = 1u << 5,  ///< sample channel count differs from the controller's
  kEventLawThrew = 1u << 6,         ///< track() or step() threw: FAULT, latched
  kEventOverBudget = 1u << 7,       ///< steps over the compute budget, too many in a row: latched
  kEventLawAllocated = 1u << 8,     ///< --check-allocations: the law allocated: latched
  kEventLawStuck = 1u << 9,         ///< a step has not returned for far longer than its budget
};

/// Why a controller stopped answering for good (HostOptions): the law can no longer be trusted,
/// so the host stops answering and the plant's guard takes over after its hold ticks.
enum class LatchedFault : std::uint32_t {
  kNone = 0,
  kThrew,       ///< track() or step() threw an exception
  kOverBudget,  ///< HostOptions::overruns_to_fault steps in a row over the compute budget
  kAllocated,   ///< the law allocated on the 10 kHz path (only with an AllocationProbe)
};

/// Counts heap allocations of the calling thread (tools/alloc_check): arm() before the law runs,
/// count() after, disarm(). Injected so that the host has no link-time tie to the allocator
/// hooks, which must live in the executable.
struct AllocationProbe {
  void (*arm)() = nullptr;
  void (*disarm)() = nullptr;
  long (*count)() = nullptr;  ///< allocations of this thread while armed, since it started
};

/// What the host holds the law to on the 10 kHz path (core/controller.h's rules, enforced).
struct HostOptions {
  /// Longest track() + step() [ns] (the file's compute_budget_s).
  std::int64_t compute_budget_ns = 100'000;
  /// Consecutive over-budget steps that fault the controller. One late step is the scheduler's
  /// doing as often as the law's; ten in a row is the law.
  int overruns_to_fault = 10;
  /// A step still running this long [ns] is reported stuck (status FAULT) by the status thread.
  std::int64_t stuck_after_ns = 100'000'000;
  /// Non-null: every track() + step() runs under it, and any allocation faults the controller.
  const AllocationProbe* allocation_probe = nullptr;
};

/// Counters of the loop since start. Plain values: copied whole into snapshots.
struct HostCounters {
  std::uint64_t samples_received = 0;
  std::uint64_t commands_sent = 0;    ///< commands produced (each one is written)
  std::uint64_t samples_skipped = 0;  ///< seq gaps: sum of (seq − last − 1) over jumps
  std::uint64_t samples_duplicate = 0;
  std::uint64_t plant_restarts = 0;
  std::uint64_t samples_rejected = 0;   ///< non-finite input or wrong channel count
  std::uint64_t commands_withheld = 0;  ///< non-finite output
  std::uint64_t commands_clamped = 0;   ///< output clamped to the controller's limits
  std::uint64_t steps_over_budget = 0;  ///< track() + step() took longer than the budget
  std::uint64_t law_allocations = 0;    ///< allocations seen in the law (AllocationProbe only)
  std::uint64_t last_sample_seq = 0;
};

/// What the status thread reports: a consistent copy of the loop's state after its latest sample,
/// plus the compute-time percentiles of the latest window the loop handed over.
struct HostSnapshot {
  HostCounters counters;
  HostState state = HostState::kStandby;
  bool tracking = false;   ///< the last sample was tracked (state follows the applied voltage)
  bool shadow_ok = false;  ///< the last command was finite and within limits (false before any)
  int channel_count = 0;
  core::ChannelArray last_voltage_v{};
  std::uint64_t compute_samples = 0;  ///< commands in the window (0: none handed over yet)
  double compute_p50_ns = 0.0;
  double compute_p99_ns = 0.0;
  double compute_max_ns = 0.0;
  LatchedFault latched_fault = LatchedFault::kNone;
  std::string fault_detail;       ///< what the law threw, or the figures of the fault
  std::int64_t stuck_for_ns = 0;  ///< > 0: a step has been running this long (state is FAULT)
};

/// Runs one controller against the plant's samples, per PROTOCOL.md, without any DDS: the
/// process wires a reader callback to on_sample() and writes what it returns. Keeping the host
/// pure makes the protocol's rules (track before step every tick, ACTIVE only when the plant names
/// this key, seq-gap accounting, no non-finite voltage ever leaving the process) testable in a
/// unit test, and keeps the 10 kHz path in one place where "no allocation, no lock, no logging"
/// can be checked by reading it: the wire types are fixed arrays, the signals and command are
/// members reused every tick, and the only cross-thread traffic is atomics. After each sample the
/// loop publishes its counters and state under a transport::Seqlock (a few relaxed atomic stores;
/// the reader retries, the loop never waits), so the status is current even when samples stop.
/// Compute times go into one of two histograms; on request the loop swaps them at its next sample
/// and the status thread reads the retired one, so neither side ever touches what the other is
/// writing.
class ControllerHost {
 public:
  using Clock = std::int64_t (*)();

  /// `id` is the controller's id; its key is transport::controller_key(id). `clock` measures
  /// compute time (CLOCK_MONOTONIC in the process; injectable for tests).
  ControllerHost(std::unique_ptr<core::Controller> controller, std::string_view id,
                 Clock clock = nullptr, HostOptions options = {});

  /// Loop thread. Answers `sample`, received at `received_ns` (same clock as `clock`): the
  /// command to write, or nullptr when there is nothing valid to send (a duplicate seq, a sample
  /// with non-finite values or the wrong channel count, or a non-finite result). Without a command
  /// the plant holds and counts a deadline miss, which is what must happen for a faulty law.
  const wire::VoltageCommand* on_sample(const wire::PlantSample& sample, std::int64_t received_ns);

  /// Status thread (one consumer): fills `out` with the loop's state after its latest sample and,
  /// when the loop has handed over a compute-time window since the last call, that window's
  /// percentiles (otherwise `out`'s compute fields are left as they were); then asks the loop
  /// for the next window. Returns true when the compute fields were refreshed.
  bool collect(HostSnapshot& out);
  /// Any thread: HostEvent bits raised since the last call.
  std::uint32_t take_events() { return events_.exchange(0, std::memory_order_acq_rel); }

  const std::string& id() const { return id_; }
  std::uint32_t key() const { return key_; }
  const core::Controller& controller() const { return *controller_; }

  // Loop-thread views (for tests and for the loop itself).
  HostState state() const { return state_; }
  bool shadow_ok() const { return shadow_ok_; }
  LatchedFault latched_fault() const { return latched_; }
  bool tracking() const { return tracking_; }
  const HostCounters& counters() const { return counters_; }
  const wire::VoltageCommand& last_command() const { return command_; }

 private:
  const wire::VoltageCommand* process(const wire::PlantSample& sample, std::int64_t received_ns);
  // The steps of process(), in their order; each returns false when the tick ends there.
  bool accept_seq(std::uint64_t seq);                   // duplicates, restarts, gaps
  bool accept_sample(const wire::PlantSample& sample);  // channel count, finite values
  void load_signals(const wire::PlantSample& sample);
  bool compute_voltage();  // track, step, never a non-finite voltage, the law's limits
  const wire::VoltageCommand* emit_command(const wire::PlantSample& sample,
                                           std::int64_t received_ns);
  void fault(HostEvent event);
  bool run_law();  // track + step under the options' checks; false: the law is faulted for good
  void latch(LatchedFault why, HostEvent event, const char* detail);
  void publish_state();
  void serve_histogram_swap();

  std::unique_ptr<core::Controller> controller_;
  std::string id_;
  std::uint32_t key_;
  Clock clock_;
  HostOptions options_;

  // Loop-thread state.
  core::PlantSignals signals_{};
  core::ChannelArray voltage_v_{};
  wire::VoltageCommand command_;
  HostCounters counters_;
  HostState state_ = HostState::kStandby;
  bool tracking_ = false;
  bool shadow_ok_ = false;
  bool have_seq_ = false;
  LatchedFault latched_ = LatchedFault::kNone;
  int overruns_in_a_row_ = 0;
  // Written once by the loop before latched_fault_ is released; read by the status thread after.
  std::array<char, 200> fault_detail_{};
  std::atomic<std::uint32_t> latched_fault_{0};
  std::atomic<std::int64_t> step_started_ns_{0};  ///< 0: no step running
  std::array<transport::LatencyHistogram, 2> compute_histograms_{};
  int active_histogram_ = 0;

  // The state after the latest sample, for the status thread (a few relaxed stores per tick).
  struct PublishedState {
    HostCounters counters;
    core::ChannelArray last_voltage_v{};
    HostState state = HostState::kStandby;
    bool tracking = false;
    bool shadow_ok = false;
  };
  transport::Seqlock<PublishedState> published_;

  // Histogram swap with the status thread: 0 idle, 1 requested, 2 ready.
  std::atomic<int> swap_state_{0};
  int retired_histogram_ = 1;
  std::atomic<std::uint32_t> events_{0};
};

}  // namespace maglev::controller_node
