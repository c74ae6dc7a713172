// plant_server's DDS side: topics in and out of the 10 kHz loop.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "plant_server/command_mailbox.h"
#include "plant_server/plant_loop.h"
#include "transport/dds_reader.h"
#include "transport/dds_writer.h"
#include "transport/latency_histogram.h"
#include "transport/loop_channel.h"
#include "transport/seqlock.h"
#include "transport/spsc_ring.h"
#include "transport/wire_types.h"

namespace maglev::plant_server {
class ScenarioRig;
}

namespace maglev::plant_server {

/// How ticks are paced. kRealtime: an absolute wall-clock schedule, commands that are not
/// in by the next tick are deadline misses (what a real rig lives with). kLockstep: tick
/// k+1 starts as soon as the awaited controllers answered k (or a timeout): deterministic,
/// faster than real time. kPaced: both — never faster than real time, but a tick waits for
/// its answers (up to the timeout) instead of missing them; for simulated rigs on machines
/// that cannot close a 10 kHz loop between processes reliably (virtual machines).
enum class ClockMode { kRealtime, kLockstep, kPaced };

struct PlantNodeOptions {
  ClockMode clock = ClockMode::kRealtime;
  // The wall-clock waits for a lockstep tick's answers and for the supervisor's heartbeat are
  // the rig's guard settings (PlantLoop::settings().guard).
  std::uint64_t max_ticks = 0;  // stop after this many ticks (0: run until stopped)
  double spin_s = 0.0;          // realtime: busy-wait this long before each tick
                                // instead of trusting the timer wake-up
  /// Who writes plant/sample: the loop thread itself (default), or a writer thread the loop
  /// hands each sample to without a lock, so that a Fast DDS write that blocks or throws (a
  /// peer that died holding a lock in shared memory) delays no tick and cannot reach the guard.
  /// The hand-off costs a wake-up per tick: bench/README.md measures both.
  bool sample_writer_thread = false;
  /// Whether the plant shares no memory with its peers (true; the default with real rig I/O):
  /// plant/sample and controller/command then go over the UDP loopback, so a controller that
  /// dies or hangs costs the plant a command and never blocks or kills a plant thread. False
  /// (the simulator's default): both by Fast DDS data sharing, faster, but a controller killed
  /// while it holds the plant's notification mutex makes a plant thread die of "owner died"
  /// (the thread guard then lands the object and ends the process), and one stopped while it
  /// holds its own blocks the plant's sample write up to Fast DDS's 1 s lock timeout.
  /// bench/README.md measures both.
  bool peer_isolation = false;
  /// Whether plant/sample and controller/command also go through the rig's loop channel
  /// (transport/loop_channel.h: shared memory of the project's own, lock-free, one futex
  /// wake-up per direction) for the controllers of this host. Controllers elsewhere, or that
  /// speak only DDS, keep using the DDS topics; the loop reads both. bench/README.md measures it.
  bool loop_channel = true;
  bool time_wake_on_cpu = false;       // also time the wake-up call's own CPU time (bench:
                                       // two system calls more per tick, ~1 us each on a VM)
  double answer_poll_s = 0.0;          // lockstep/paced: poll for a tick's answers this long
                                       // before sleeping on them (saves a wake-up per tick
                                       // at the cost of CPU; bench/README.md)
  int stats_every_ticks = 1000;        // LoopStats period (10 Hz at Ts = 100 us)
  double stop_landing_timeout_s = 10;  // Ctrl-C: longest wait for the guard's landing
  double wait_for_recorder_s = 3.0;    // before tick 0, wait this long for trace_readers
  int trace_readers = 1;               // plant/trace readers (the recorder; with a recorder
                                       // process it and the supervisor), so a recording starts
                                       // at seq 0
  transport::wire::PlantInfo info;     // published once, transient local
  /// The simulated rig's scenario, or null: its forces and true values are recorded with every
  /// sample on plant/trace. Read on the loop thread only.
  const ScenarioRig* scenario = nullptr;
};

/// Runs a PlantLoop against the rig's topics. The loop thread (the caller of run())
/// publishes plant/sample itself — best effort, keep last 1, data sharing, so the write
/// never blocks — and hands everything else to helper threads through lock-free rings:
/// the trace thread batches consecutive samples onto plant/trace (reliable), the stats
/// thread publishes LoopStats. DDS listener threads deposit commands into the
/// CommandMailbox and the directive into a Seqlock; the loop never waits on them except,
/// in lockstep mode, for the controllers it was told to wait for (bounded by a timeout).
class PlantNode {
 public:
  PlantNode(transport::Participant& participant, PlantLoop& loop, const PlantNodeOptions& options);
  ~PlantNode();

  /// Runs until `stop` (first request: the guard lands the object, then run() returns;
  /// `abort` returns at once with the coils de-energised) or max_ticks. Returns ticks run.
  std::uint64_t run(const std::atomic<bool>& stop, const std::atomic<bool>& abort);

  std::uint64_t deadline_misses() const { return deadline_misses_total_; }
  /// Whole-run round trip (sample publish -> active command receipt) and wake-up lateness.
  const transport::LatencyHistogram& run_round_trip() const { return run_round_trip_; }
  const transport::LatencyHistogram& run_lateness() const { return run_lateness_; }
  /// Whole-run time the loop thread spends per tick (sample, publish, integrate), without the
  /// loop channel's wake-up call (run_wake_call).
  const transport::LatencyHistogram& run_tick_compute() const { return run_tick_compute_; }
  /// The loop channel's FUTEX_WAKE of the waiting controllers, after the coils were driven;
  /// under SCHED_OTHER it includes a woken controller that runs first on the plant's CPU.
  const transport::LatencyHistogram& run_wake_call() const { return run_wake_call_; }
  /// The loop channel's futex wake-up system calls so far (0 without a loop channel).
  std::uint64_t loop_wake_calls() const { return loop_channel_ ? loop_channel_->wake_calls() : 0; }
  /// The tick work with the wake-up call in it (what run_tick_compute measured before the two
  /// were told apart).
  const transport::LatencyHistogram& run_tick_with_wake() const { return run_tick_with_wake_; }
  /// With time_wake_on_cpu: the wake-up call's CPU time on the plant's own thread (its wall time
  /// less the time a woken controller ran on this CPU before the call returned), and the tick
  /// work with that in it. Empty otherwise.
  const transport::LatencyHistogram& run_wake_on_cpu() const { return run_wake_on_cpu_; }
  const transport::LatencyHistogram& run_tick_with_wake_on_cpu() const {
    return run_tick_with_wake_on_cpu_;
  }
  /// The plant/sample write alone (on one host: one data-sharing notification per subscribed
  /// controller), on whichever thread writes it; read it after run() returned.
  const transport::LatencyHistogram& run_sample_write() const { return run_sample_write_; }
  /// Of the tick work, all but the sample write or hand-off (guard, physics, trace enqueue).
  const transport::LatencyHistogram& run_tick_local() const { return run_tick_local_; }
  /// Realtime and paced: wake-up for tick k to u_k applied (sampled, decided, traced, driven).
  const transport::LatencyHistogram& run_coils_driven() const { return run_coils_driven_; }
  std::uint64_t trace_dropped() const { return trace_dropped_.load(); }
  std::uint64_t schedule_slips() const { return schedule_slips_; }
  /// Ticks at which the selected controller's answer to the previous sample was not in,
  /// in any mode (deadline_misses() counts only those that mattered: coils driven).
  std::uint64_t late_answers() const { return late_answers_; }
  /// Lockstep/paced ticks that went ahead without every awaited answer (timeout).
  std::uint64_t lockstep_timeouts() const { return lockstep_timeouts_; }
  /// Who may drive the coils (controller keys' owners, the supervisor) and what was refused.
  const CommandProvenance& provenance() const { return provenance_; }
  /// After run(): the plant/sample writer thread did not end (stuck inside Fast DDS, e.g. on a
  /// lock a dead peer held); the process must then exit without tearing DDS down.
  bool sample_writer_stuck() const { return sample_writer_stuck_.load(std::memory_order_relaxed); }
  /// Writes that Fast DDS refused or threw on, on any of the plant's topics.
  std::uint64_t write_errors() const {
    return sample_writer_->write_errors() + trace_writer_->write_errors() +
           stats_writer_->write_errors() + info_writer_->write_errors();
  }

 private:
  void on_command(const transport::wire::VoltageCommand& command,
                  const transport::PeerOrigin& from);
  /// Under DDS Security, only an identity whose role is "supervisor" may direct the plant (the
  /// permissions say so too; this holds if they were signed too widely). Refusals are counted.
  bool may_direct(const transport::PeerOrigin& from);
  void on_directive(const transport::wire::SupervisorDirective& directive,
                    const transport::PeerOrigin& from);
  void trace_thread_main();
  void stats_thread_main();
  void sample_thread_main();
  /// Loop side of the hand-off: publishes the new count, wakes the writer only if it sleeps.
  void wake_sample_thread();
  /// Ends the sample writer thread; false if it did not end within `timeout_ns` (blocked in
  /// Fast DDS, or parked by the DDS thread guard): sample_writer_stuck() then holds.
  bool stop_sample_thread(std::int64_t timeout_ns);
  // The steps of one tick of run(), in their order.
  /// Whether the run ends before tick k (max_ticks, abort, or a stop whose landing is done or
  /// overdue); the first stop request starts the landing's deadline.
  bool run_is_over(std::uint64_t k, bool stopping, const std::atomic<bool>& abort);
  /// Realtime and paced: sleeps until the tick's deadline and measures the wake-up lateness.
  void wait_for_deadline();
  bool supervisor_alive(std::int64_t now_ns) const;
  /// Round trip of the selected controller's answer to sample k-1.
  void measure_round_trip(std::uint64_t k, const TickRecord& record);
  /// Sample k into the loop channel (or the writer thread's hand-off), visible but not yet
  /// announced: no system call.
  void publish_sample(std::uint64_t k, const TickRecord& record);
  /// After the coils are driven: wakes the waiting controllers (and the writer thread) and
  /// writes the sample to DDS readers, if any.
  void announce_sample();
  void enqueue_trace();
  /// Lockstep and paced: waits for the awaited controllers' answers to sample k (an idle
  /// lockstep plant, with none to wait for, is paced in real time instead).
  void wait_for_answers(std::uint64_t k, const Directive& directive);
  /// Waits for the awaited controllers' answers to sample k; returns false if there were none
  /// to wait for.
  bool wait_lockstep(std::uint64_t k, const Directive& directive);
  void collect_stats(std::uint64_t k, const TickRecord& record, bool force);

  transport::Participant& participant_;
  std::atomic<std::int64_t> last_role_warning_ns_{0};
  PlantLoop& loop_;
  PlantNodeOptions options_;

  std::unique_ptr<transport::LoopChannelHost> loop_channel_;  // null with loop_channel off
  CommandMailbox mailbox_;  // the loop channel's slots, or its own
  transport::Seqlock<Directive> directive_;
  std::atomic<std::int64_t> last_heartbeat_ns_{0};
  // CLOCK_MONOTONIC [ns] since which the loop waits for a lockstep/paced tick's answers, 0 when
  // it does not: the stats thread keeps the supervisor's "plant alive" fresh through a long wait.
  std::atomic<std::int64_t> answer_wait_since_ns_{0};
  std::atomic<std::uint64_t> commands_ignored_{0};

  struct TraceEntry {
    transport::wire::PlantSample sample;
    transport::wire::ScenarioSample scenario;
  };
  using SampleRing = transport::SpscRing<TraceEntry, 16384>;
  using StatsRing = transport::SpscRing<transport::wire::LoopStats, 64>;
  /// A sample as the loop hands it to the sample writer thread: the loop channel's plain copy.
  using OutgoingSample = transport::LoopSample;
  transport::Seqlock<OutgoingSample> outgoing_;
  static_assert(sizeof(std::atomic<std::uint32_t>) == 4, "the hand-off counter is a futex word");
  std::atomic<std::uint32_t> outgoing_count_{0};  // bumped per hand-off; the writer waits on it
  std::atomic<bool> sample_thread_stop_{false};
  std::atomic<bool> sample_thread_done_{false};
  std::atomic<bool> sample_writer_stuck_{false};
  std::atomic<bool> sample_thread_waiting_{false};
  std::atomic<std::uint64_t> samples_written_{0};
  std::thread sample_thread_;
  std::unique_ptr<SampleRing> sample_ring_;
  std::unique_ptr<StatsRing> stats_ring_;
  std::atomic<std::uint64_t> trace_dropped_{0};
  std::atomic<bool> helpers_stop_{false};

  // Loop-thread state.
  const std::int64_t period_ns_;
  const std::int64_t supervisor_timeout_ns_;
  /// Paced: how far behind its schedule the loop may fall and still catch up (100 ms).
  static constexpr std::int64_t kPacedCatchUpPeriods = 1000;
  const std::int64_t spin_ns_;
  const std::int64_t answer_poll_ns_;
  // Declared before the readers whose listeners use it.
  CommandProvenance provenance_;
  CommandProvenance::Refusal last_refusal_;  // loop thread: the last one LoopStats reported
  std::int64_t next_deadline_ns_ = 0;
  std::int64_t stop_deadline_ns_ = 0;  // 0: no stop requested yet
  // This tick's sample as the loop channel and the writer thread's hand-off hold it.
  transport::LoopSample loop_sample_;
  TraceEntry trace_entry_;  // this tick's sample (published as is) and its scenario record
  transport::LatencyHistogram round_trip_;
  transport::LatencyHistogram lateness_;
  transport::LatencyHistogram run_round_trip_;
  transport::LatencyHistogram run_lateness_;
  transport::LatencyHistogram run_tick_compute_;
  transport::LatencyHistogram run_sample_write_;
  transport::LatencyHistogram run_tick_local_;
  transport::LatencyHistogram run_coils_driven_;
  transport::LatencyHistogram run_wake_call_;
  transport::LatencyHistogram run_tick_with_wake_;
  transport::LatencyHistogram run_wake_on_cpu_;
  transport::LatencyHistogram run_tick_with_wake_on_cpu_;
  std::int64_t last_write_ns_ = 0;
  std::int64_t last_wake_ns_ = 0;
  std::int64_t last_wake_cpu_ns_ = 0;
  std::int64_t tick_compute_max_ns_ = 0;
  std::uint64_t deadline_misses_total_ = 0;
  std::uint64_t deadline_misses_window_ = 0;
  std::uint64_t schedule_slips_ = 0;
  std::uint64_t late_answers_ = 0;
  std::uint64_t lockstep_timeouts_ = 0;
  std::uint64_t window_first_seq_ = 0;
  std::int64_t previous_publish_ns_ = 0;
  struct WaitState {
    std::uint32_t key = 0;
    int timeouts = 0;
  };
  std::array<WaitState, wire::MAX_LOCKSTEP_WAIT_KEYS> lockstep_waits_{};

  std::unique_ptr<transport::Writer<transport::wire::PlantSamplePubSubType>> sample_writer_;
  std::unique_ptr<transport::Writer<transport::wire::PlantTracePubSubType>> trace_writer_;
  std::unique_ptr<transport::Writer<transport::wire::LoopStatsPubSubType>> stats_writer_;
  std::unique_ptr<transport::Writer<transport::wire::PlantInfoPubSubType>> info_writer_;
  std::unique_ptr<transport::Reader<transport::wire::VoltageCommandPubSubType>> command_reader_;
  std::unique_ptr<transport::Reader<transport::wire::SupervisorDirectivePubSubType>>
      directive_reader_;
  std::unique_ptr<transport::Reader<transport::wire::SupervisorStatePubSubType>> heartbeat_reader_;
  std::unique_ptr<transport::Reader<transport::wire::ControllerStatusPubSubType>> status_reader_;
  int peers_lost_watch_ = 0;
  std::thread trace_thread_;
  std::thread stats_thread_;
};

}  // namespace maglev::plant_server
