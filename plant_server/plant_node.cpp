#include "plant_server/plant_node.h"

#include <linux/futex.h>
#include <spdlog/spdlog.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <thread>

#include "plant_server/disturbed_rig.h"
#include "transport/identity.h"
#include "transport/loop_clock.h"
#include "transport/loop_wire.h"
#include "transport/topics.h"

namespace maglev::plant_server {

namespace wire = transport::wire;
namespace topics = transport::topics;
using transport::QosRole;

namespace {
constexpr std::size_t kTraceBatch = wire::TRACE_BATCH;
// A controller key may pass to another participant after its owner was silent this long: the
// supervisor's "controller lost" default, and controller_node's IdClaim lost timeout.
constexpr double kControllerLostAfterS = 0.5;

std::int64_t seconds_to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

// CPU time of the calling thread: a system call (CLOCK_THREAD_CPUTIME_ID has no vDSO path), so
// only for the --time-wake-on-cpu measurement.
std::int64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::unique_ptr<transport::LoopChannelHost> make_loop_channel(
    const transport::Participant& participant, bool enabled) {
  if (!enabled) return nullptr;
  return std::make_unique<transport::LoopChannelHost>(participant.domain_id(), participant.rig());
}
CommandMailbox make_mailbox(transport::LoopChannelHost* channel) {
  return channel != nullptr ? CommandMailbox(channel->commands()) : CommandMailbox();
}
}  // namespace

PlantNode::PlantNode(transport::Participant& participant, PlantLoop& loop,
                     const PlantNodeOptions& options)
    : participant_(participant),
      loop_(loop),
      options_(options),
      loop_channel_(make_loop_channel(participant, options.loop_channel)),
      mailbox_(make_mailbox(loop_channel_.get())),
      sample_ring_(std::make_unique<SampleRing>()),
      stats_ring_(std::make_unique<StatsRing>()),
      period_ns_(seconds_to_ns(loop.settings().sample_period_s)),
      supervisor_timeout_ns_(seconds_to_ns(loop.settings().guard.supervisor_timeout_s)),
      spin_ns_(seconds_to_ns(options.spin_s)),
      answer_poll_ns_(seconds_to_ns(options.answer_poll_s)),
      provenance_(seconds_to_ns(kControllerLostAfterS), supervisor_timeout_ns_) {
  mailbox_.set_provenance(&provenance_);
  sample_writer_ = std::make_unique<transport::Writer<wire::PlantSamplePubSubType>>(
      participant, topics::kPlantSample, QosRole::kLoop,
      options.peer_isolation ? transport::DataSharing::kOff : transport::DataSharing::kAsProfile);
  trace_writer_ = std::make_unique<transport::Writer<wire::PlantTracePubSubType>>(
      participant, topics::kPlantTrace, QosRole::kTrace);
  stats_writer_ = std::make_unique<transport::Writer<wire::LoopStatsPubSubType>>(
      participant, topics::kPlantStats, QosRole::kStatus);
  info_writer_ = std::make_unique<transport::Writer<wire::PlantInfoPubSubType>>(
      participant, topics::kPlantInfo, QosRole::kLatched);
  command_reader_ = std::make_unique<transport::Reader<wire::VoltageCommandPubSubType>>(
      participant, topics::kControllerCommand,
      options.peer_isolation ? QosRole::kCommand : QosRole::kLoop,
      [this](const wire::VoltageCommand& c, const auto& info) {
        on_command(c, transport::writer_origin(info));
      });
  directive_reader_ = std::make_unique<transport::Reader<wire::SupervisorDirectivePubSubType>>(
      participant, topics::kSupervisorDirective, QosRole::kLatched,
      [this](const wire::SupervisorDirective& d, const auto& info) {
        on_directive(d, transport::writer_origin(info));
      });
  heartbeat_reader_ = std::make_unique<transport::Reader<wire::SupervisorStatePubSubType>>(
      participant, topics::kSupervisorState, QosRole::kLatched,
      [this](const wire::SupervisorState&, const auto& info) {
        const std::int64_t now_ns = transport::monotonic_ns();
        const transport::PeerOrigin from = transport::writer_origin(info);
        if (!may_direct(from)) return;
        // Only the bound supervisor keeps the guard from landing: another one's heartbeat would
        // keep a plant alive that nobody directs.
        if (provenance_.on_supervisor(from, now_ns) == CommandProvenance::Verdict::kRefused) return;
        last_heartbeat_ns_.store(now_ns, std::memory_order_relaxed);
      });
  // A key belongs to the participant that announced itself for it first (command_provenance.h).
  status_reader_ = std::make_unique<transport::Reader<wire::ControllerStatusPubSubType>>(
      participant, topics::kControllerStatus, QosRole::kStatus,
      [this](const wire::ControllerStatus& s, const auto& info) {
        provenance_.on_controller_status(s.controller_key(), transport::writer_origin(info),
                                         transport::monotonic_ns());
      });
  peers_lost_watch_ = participant.watch_peers_lost(
      [this](const transport::PeerOrigin& who) { provenance_.on_participant_lost(who); });
  info_writer_->write(options_.info);
  if (options_.sample_writer_thread) sample_thread_ = std::thread([this] { sample_thread_main(); });
  trace_thread_ = std::thread([this] { trace_thread_main(); });
  stats_thread_ = std::thread([this] { stats_thread_main(); });
}

PlantNode::~PlantNode() {
  if (!stop_sample_thread(seconds_to_ns(2.0))) {
    // The writer is stuck inside Fast DDS; tearing the writer down under it would hang or crash.
    // The coils were de-energised when run() ended, so leave without teardown.
    spdlog::critical("plant_server: the plant/sample writer thread is stuck in Fast DDS; exiting");
    spdlog::default_logger()->flush();
    std::_Exit(3);
  }
  helpers_stop_.store(true);
  if (trace_thread_.joinable()) trace_thread_.join();
  if (stats_thread_.joinable()) stats_thread_.join();
  // Readers go first so no listener runs into a half-destroyed node.
  participant_.unwatch_peers_lost(peers_lost_watch_);
  status_reader_.reset();
  command_reader_.reset();
  directive_reader_.reset();
  heartbeat_reader_.reset();
}

void PlantNode::on_command(const wire::VoltageCommand& command, const transport::PeerOrigin& from) {
  const std::uint32_t key = command.controller_key();
  const std::int64_t now_ns = transport::monotonic_ns();
  const auto verdict = provenance_.on_dds_command(key, from, now_ns);
  if (verdict != CommandProvenance::Verdict::kOwner &&
      verdict != CommandProvenance::Verdict::kBound)
    return;  // counted: another participant owns the key; its slot keeps the owner's command
  Directive d;
  directive_.load(d);
  bool known = key == d.active_key;
  for (int i = 0; i < d.wait_key_count; ++i) known = known || key == d.wait_keys[i];
  if (!known) commands_ignored_.fetch_add(1, std::memory_order_relaxed);
  const int channels =
      std::clamp<int>(static_cast<int>(command.channel_count()), 0, core::kMaxChannels);
  mailbox_.post(key, command.sample_seq(), channels, command.voltage_v().data(), now_ns, from);
}

bool PlantNode::may_direct(const transport::PeerOrigin& from) {
  if (!participant_.security_enabled()) return true;
  const std::string subject = participant_.peer_subject(from);
  if (transport::role_of_subject(subject) == "supervisor") return true;
  provenance_.refuse_directive(from);
  const std::int64_t now_ns = transport::monotonic_ns();
  if (now_ns - last_role_warning_ns_.load(std::memory_order_relaxed) > seconds_to_ns(1.0)) {
    last_role_warning_ns_.store(now_ns, std::memory_order_relaxed);
    spdlog::warn("plant_server: refused a directive or heartbeat from {} ({}): not a supervisor",
                 transport::origin_text(from),
                 subject.empty() ? "no authenticated subject" : subject);
  }
  return false;
}

void PlantNode::on_directive(const wire::SupervisorDirective& w,
                             const transport::PeerOrigin& from) {
  if (!may_direct(from)) return;
  // Counted when refused: the plant takes directives from the supervisor it bound to only, and
  // never one older than what it took (a replay).
  const auto verdict = provenance_.on_directive(from, w.directive_seq(), transport::monotonic_ns());
  if (verdict == CommandProvenance::Verdict::kRefused ||
      verdict == CommandProvenance::Verdict::kStale)
    return;
  Directive d;
  d.directive_seq = w.directive_seq();
  d.mode = static_cast<PlantMode>(w.plant_mode());
  d.active_key = w.active_controller_key();
  d.switch_at_seq = w.switch_at_seq();
  for (int c = 0; c < core::kMaxChannels; ++c) d.reference_target_m[c] = w.reference_target_m()[c];
  d.reference_rate_m_s = w.reference_rate_m_s();
  d.wait_key_count =
      static_cast<int>(std::min<std::size_t>(w.lockstep_wait_keys().size(), d.wait_keys.size()));
  for (int i = 0; i < d.wait_key_count; ++i) d.wait_keys[i] = w.lockstep_wait_keys()[i];
  directive_.store(d);
}

bool PlantNode::wait_lockstep(std::uint64_t k, const Directive& d) {
  // Keep per-key timeout counts across ticks; a controller that missed hold_ticks in a
  // row is not waited for until it answers again, so a dead one costs the run only a
  // bounded number of timeouts.
  std::array<std::uint32_t, wire::MAX_LOCKSTEP_WAIT_KEYS> waiting{};
  int count = 0;
  for (int i = 0; i < d.wait_key_count; ++i) {
    WaitState* state = nullptr;
    for (auto& w : lockstep_waits_) {
      if (w.key == d.wait_keys[i]) state = &w;
    }
    if (state == nullptr) {
      for (auto& w : lockstep_waits_) {
        if (w.key == 0) {
          w = {d.wait_keys[i], 0};
          state = &w;
          break;
        }
      }
    }
    if (state == nullptr) continue;
    if (state->timeouts >= loop_.settings().guard.hold_ticks &&
        mailbox_.answered_seq(state->key) < k)
      continue;
    waiting[count++] = state->key;
  }
  if (count == 0) return false;
  auto all_answered = [&] {
    for (int i = 0; i < count; ++i) {
      if (mailbox_.answered_seq(waiting[i]) < k) return false;
    }
    return true;
  };
  answer_wait_since_ns_.store(transport::monotonic_ns(), std::memory_order_relaxed);
  if (!mailbox_.wait_for(all_answered, seconds_to_ns(loop_.settings().guard.lockstep_timeout_s),
                         answer_poll_ns_)) {
    ++lockstep_timeouts_;
  }
  answer_wait_since_ns_.store(0, std::memory_order_relaxed);
  for (int i = 0; i < count; ++i) {
    for (auto& w : lockstep_waits_) {
      if (w.key != waiting[i]) continue;
      w.timeouts = mailbox_.answered_seq(w.key) >= k ? 0 : w.timeouts + 1;
    }
  }
  return true;
}

void PlantNode::collect_stats(std::uint64_t k, const TickRecord& record, bool force) {
  if (record.deadline_miss) {
    ++deadline_misses_total_;
    ++deadline_misses_window_;
  }
  if (!force &&
      (k + 1 - window_first_seq_) < static_cast<std::uint64_t>(options_.stats_every_ticks))
    return;
  wire::LoopStats stats;
  stats.window_first_seq(window_first_seq_);
  stats.window_last_seq(k);
  stats.ticks_total(k + 1);
  stats.deadline_misses_total(deadline_misses_total_);
  stats.deadline_misses_window(deadline_misses_window_);
  stats.commands_ignored_unknown(commands_ignored_.load(std::memory_order_relaxed));
  stats.commands_rejected_invalid(loop_.commands_rejected_invalid());
  stats.trace_dropped_total(trace_dropped_.load(std::memory_order_relaxed));
  stats.guard_engagements(loop_.guard_engagements());
  stats.schedule_slips(schedule_slips_);
  stats.commands_overflow(mailbox_.overflow_count());
  stats.write_errors_total(write_errors());
  stats.round_trip_p50_ns(round_trip_.percentile_ns(0.5));
  stats.round_trip_p99_ns(round_trip_.percentile_ns(0.99));
  stats.round_trip_max_ns(round_trip_.max_ns());
  stats.lateness_p99_ns(lateness_.percentile_ns(0.99));
  stats.lateness_max_ns(lateness_.max_ns());
  stats.tick_compute_max_ns(static_cast<double>(tick_compute_max_ns_));
  stats.commands_refused_not_owner(provenance_.commands_refused());
  stats.claims_refused(provenance_.claims_refused());
  stats.directives_refused(provenance_.directives_refused());
  provenance_.try_last_refusal(last_refusal_);  // keeps the one before if being written
  stats.last_refused_key(last_refusal_.key);
  stats.last_refused_origin(last_refusal_.origin);
  stats_ring_->push(stats);  // a full ring only loses a statistics window, never a sample
  round_trip_.reset();
  lateness_.reset();
  tick_compute_max_ns_ = 0;
  deadline_misses_window_ = 0;
  window_first_seq_ = k + 1;
}

bool PlantNode::run_is_over(std::uint64_t k, bool stopping, const std::atomic<bool>& abort) {
  if (options_.max_ticks != 0 && k >= options_.max_ticks) return true;
  if (abort.load(std::memory_order_relaxed)) return true;
  if (!stopping) return false;
  const std::int64_t now_ns = transport::monotonic_ns();
  if (stop_deadline_ns_ == 0)
    stop_deadline_ns_ = now_ns + seconds_to_ns(options_.stop_landing_timeout_s);
  return !drives_coils(loop_.mode()) || now_ns > stop_deadline_ns_;
}

void PlantNode::wait_for_deadline() {
  transport::sleep_until_ns(next_deadline_ns_, spin_ns_);
  const std::int64_t woke_ns = transport::monotonic_ns();
  const std::int64_t late_ns = woke_ns - next_deadline_ns_;
  lateness_.record(late_ns);
  run_lateness_.record(late_ns);
  // A stall of several periods: re-anchor instead of bursting the missed ticks. A real rig
  // lives in wall time, so realtime re-anchors after two periods. A paced simulation does not:
  // it catches up on a tick whose answers were slow, so that it keeps real time on average
  // whenever the controllers answer within the period on average, and only a long stall
  // re-anchors.
  const std::int64_t slip_ns =
      options_.clock == ClockMode::kPaced ? kPacedCatchUpPeriods * period_ns_ : 2 * period_ns_;
  if (late_ns > slip_ns) {
    ++schedule_slips_;
    next_deadline_ns_ = woke_ns;
  }
  next_deadline_ns_ += period_ns_;
}

bool PlantNode::supervisor_alive(std::int64_t now_ns) const {
  const std::int64_t heartbeat = last_heartbeat_ns_.load(std::memory_order_relaxed);
  return heartbeat != 0 && now_ns - heartbeat < supervisor_timeout_ns_;
}

void PlantNode::measure_round_trip(std::uint64_t k, const TickRecord& record) {
  // Applied or not (ARMED measures the loop without driving the coils). Read before sample k
  // goes out, so a quick answer to k cannot hide the one to k-1.
  if (record.active_key == 0 || previous_publish_ns_ == 0) return;
  ReceivedCommand answer;
  if (mailbox_.read(record.active_key, answer) && answer.sample_seq + 1 == k) {
    round_trip_.record(answer.received_ns - previous_publish_ns_);
    run_round_trip_.record(answer.received_ns - previous_publish_ns_);
  } else {
    ++late_answers_;
  }
}

void PlantNode::publish_sample(std::uint64_t k, const TickRecord& record) {
  wire::PlantSample& sample = trace_entry_.sample;  // filled in place: no copy per tick
  sample.seq(k);
  sample.t_ns(static_cast<std::int64_t>(k) * period_ns_);
  for (int c = 0; c < core::kMaxChannels; ++c) {
    sample.gap_m()[c] = record.signals.gap_m[c];
    sample.coil_current_a()[c] = record.signals.coil_current_a[c];
    sample.reference_m()[c] = record.signals.reference_m[c];
    sample.applied_voltage_v()[c] = record.signals.applied_voltage_v[c];
  }
  sample.channel_count(static_cast<std::uint32_t>(record.signals.channel_count));
  sample.active_controller_key(record.active_key);
  sample.plant_mode(static_cast<std::uint32_t>(record.mode));
  const bool waits_for_answers = options_.clock != ClockMode::kRealtime;
  sample.flags(record.flags | (waits_for_answers ? tick_flags::kLockstep : 0u));
  if (options_.sample_writer_thread || loop_channel_) {
    transport::to_loop_sample(sample, loop_sample_);
    if (options_.sample_writer_thread) outgoing_.store(loop_sample_);
    if (loop_channel_) loop_channel_->store(loop_sample_);
  }
  // From here a controller that looks can take it; round trips count the wake-up too.
  previous_publish_ns_ = transport::monotonic_ns();
}

void PlantNode::announce_sample() {
  // The wake-up call is timed on its own: under SCHED_OTHER the controller it wakes may run on
  // this CPU before the call returns, which is the controller's time, spent after the coils were
  // driven, and not the plant's work (under SCHED_FIFO the call costs p99 ~6 us; bench/README).
  last_wake_ns_ = 0;
  if (loop_channel_) {
    const std::int64_t cpu_start_ns = options_.time_wake_on_cpu ? thread_cpu_ns() : 0;
    const std::int64_t wake_start_ns = transport::monotonic_ns();
    loop_channel_->wake(options_.clock != ClockMode::kRealtime);
    last_wake_ns_ = transport::monotonic_ns() - wake_start_ns;
    run_wake_call_.record(last_wake_ns_);
    if (options_.time_wake_on_cpu) {
      last_wake_cpu_ns_ = thread_cpu_ns() - cpu_start_ns;
      run_wake_on_cpu_.record(last_wake_cpu_ns_);
    }
  }
  const std::int64_t start_ns = transport::monotonic_ns();
  if (options_.sample_writer_thread) {
    wake_sample_thread();  // lock-free: the DDS write happens on the writer thread
    last_write_ns_ = 0;
    return;
  }
  // With no DDS reader (every controller on the loop channel) a write would only cost time.
  if (sample_writer_->matched_readers() > 0) sample_writer_->write(trace_entry_.sample);
  last_write_ns_ = transport::monotonic_ns() - start_ns;
  run_sample_write_.record(last_write_ns_);
}

void PlantNode::enqueue_trace() {
  if (options_.clock == ClockMode::kLockstep) {
    // Lockstep is not real time: rather than lose trace samples, wait for the trace thread to
    // drain.
    while (sample_ring_->size() > SampleRing::capacity() * 3 / 4) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  if (options_.scenario != nullptr) {
    const ScenarioRig& sc = *options_.scenario;
    for (int c = 0; c < core::kMaxChannels; ++c) {
      trace_entry_.scenario.disturbance_force_n()[c] = sc.disturbance_force_n()[c];
      trace_entry_.scenario.true_gap_m()[c] = sc.true_gap_m()[c];
      trace_entry_.scenario.true_coil_current_a()[c] = sc.true_coil_current_a()[c];
    }
  }
  if (!sample_ring_->push(trace_entry_)) trace_dropped_.fetch_add(1, std::memory_order_relaxed);
}

void PlantNode::wait_for_answers(std::uint64_t k, const Directive& directive) {
  if (options_.clock == ClockMode::kRealtime) return;
  // While the guard drives no controller's answer is used: a tick must not wait for one (after
  // a peer's crash there may be nobody left who can answer, or nothing left to deliver it).
  const bool guard_drives = loop_.mode() == PlantMode::kFallback;
  if ((guard_drives || !wait_lockstep(k, directive)) && options_.clock == ClockMode::kLockstep) {
    // No controller to wait for: pace in real time so an idle lockstep plant does not spin.
    std::this_thread::sleep_for(std::chrono::nanoseconds(period_ns_));
  }
}

std::uint64_t PlantNode::run(const std::atomic<bool>& stop, const std::atomic<bool>& abort) {
  trace_writer_->wait_for_readers(
      options_.trace_readers,
      std::chrono::milliseconds(static_cast<std::int64_t>(options_.wait_for_recorder_s * 1000)));
  next_deadline_ns_ = transport::monotonic_ns() + 1'000'000;
  stop_deadline_ns_ = 0;
  std::uint64_t k = 0;
  Directive directive;
  for (;; ++k) {
    const bool stopping = stop.load(std::memory_order_relaxed);
    if (run_is_over(k, stopping, abort)) break;
    if (options_.clock != ClockMode::kLockstep) wait_for_deadline();
    const std::int64_t tick_start_ns = transport::monotonic_ns();
    // A directive being written right now is taken at the next tick; the loop never spins on it.
    directive_.try_load(directive);
    const TickRecord& record =
        loop_.prepare(k, directive, mailbox_, supervisor_alive(tick_start_ns), stopping);
    measure_round_trip(k, record);
    publish_sample(k, record);
    enqueue_trace();
    loop_.apply();
    // The coils are driven before anyone is woken: the wake-up and the DDS write (and, under
    // SCHED_OTHER, a woken controller that preempts the plant) come after u_k is out.
    run_coils_driven_.record(transport::monotonic_ns() - tick_start_ns);
    announce_sample();
    const std::int64_t tick_ns = transport::monotonic_ns() - tick_start_ns - last_wake_ns_;
    tick_compute_max_ns_ = std::max(tick_compute_max_ns_, tick_ns);
    run_tick_compute_.record(tick_ns);
    run_tick_with_wake_.record(tick_ns + last_wake_ns_);
    if (options_.time_wake_on_cpu) run_tick_with_wake_on_cpu_.record(tick_ns + last_wake_cpu_ns_);
    run_tick_local_.record(tick_ns - last_write_ns_);
    collect_stats(k, record, false);
    wait_for_answers(k, directive);
  }
  loop_.de_energise();  // whatever state the loop was in, leave the coils at 0 V
  if (!stop_sample_thread(seconds_to_ns(2.0))) {
    spdlog::error(
        "plant_server: the plant/sample writer thread did not end within 2 s (blocked "
        "in Fast DDS); the loop was not held up by it");
  }
  return k;
}

void PlantNode::sample_thread_main() {
  // Everything the loop must not wait for on the way out: the serialisation, the data-sharing
  // notifications (shared-memory locks of every subscribed process) and Fast DDS's own locks.
  wire::PlantSample sample;
  std::uint32_t seen = 0;
  for (;;) {
    // A plain futex wait: std::atomic::wait's spin phase yields the CPU (sched_yield), which on
    // a loaded machine hands it to another process for a whole time slice.
    while (outgoing_count_.load(std::memory_order_acquire) == seen) {
      sample_thread_waiting_.store(true, std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_seq_cst);  // pairs with wake_sample_thread()
      if (outgoing_count_.load(std::memory_order_relaxed) == seen) {
        syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&outgoing_count_), FUTEX_WAIT_PRIVATE,
                seen, nullptr, nullptr, 0);
      }
      sample_thread_waiting_.store(false, std::memory_order_relaxed);
    }
    if (sample_thread_stop_.load(std::memory_order_acquire)) break;
    seen = outgoing_count_.load(std::memory_order_acquire);
    OutgoingSample out;
    outgoing_.load(out);  // the newest one: keep-last-1 semantics, as the topic's QoS
    transport::to_wire_sample(out, sample);
    const std::int64_t start_ns = transport::monotonic_ns();
    sample_writer_->write(sample);
    run_sample_write_.record(transport::monotonic_ns() - start_ns);
    samples_written_.fetch_add(1, std::memory_order_relaxed);
  }
  sample_thread_done_.store(true, std::memory_order_release);
}

void PlantNode::wake_sample_thread() {
  outgoing_count_.fetch_add(1, std::memory_order_release);
  std::atomic_thread_fence(std::memory_order_seq_cst);  // pairs with the waiter's fence
  // A system call only while the writer thread sleeps.
  if (sample_thread_waiting_.load(std::memory_order_relaxed)) {
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&outgoing_count_), FUTEX_WAKE_PRIVATE, 1,
            nullptr, nullptr, 0);
  }
}

bool PlantNode::stop_sample_thread(std::int64_t timeout_ns) {
  if (!sample_thread_.joinable()) return true;
  if (sample_writer_stuck_.load(std::memory_order_relaxed)) timeout_ns = 0;  // tried already
  sample_thread_stop_.store(true, std::memory_order_release);
  wake_sample_thread();
  const std::int64_t give_up_ns = transport::monotonic_ns() + timeout_ns;
  while (!sample_thread_done_.load(std::memory_order_acquire)) {
    if (transport::monotonic_ns() > give_up_ns) {
      sample_writer_stuck_.store(true, std::memory_order_relaxed);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  sample_thread_.join();
  return true;
}

void PlantNode::trace_thread_main() {
  wire::PlantTrace trace;
  trace.samples().reserve(kTraceBatch);
  const bool with_scenario = options_.scenario != nullptr;
  if (with_scenario) trace.scenario().reserve(kTraceBatch);
  TraceEntry entry;
  const wire::PlantSample& sample = entry.sample;
  std::uint64_t expected_seq = 0;
  bool have_expected = false;
  std::uint64_t dropped_before = 0;
  auto flush = [&] {
    if (trace.samples().empty()) return;
    trace.first_seq(trace.samples().front().seq());
    trace.dropped_before(dropped_before);
    trace_writer_->write(trace);
    trace.samples().clear();
    trace.scenario().clear();
    dropped_before = 0;
  };
  auto last_flush = std::chrono::steady_clock::now();
  for (;;) {
    bool got = false;
    while (sample_ring_->pop(entry)) {
      got = true;
      if (have_expected && sample.seq() != expected_seq) {
        flush();  // a batch holds consecutive seqs only
        dropped_before = sample.seq() - expected_seq;
      }
      trace.samples().push_back(sample);
      if (with_scenario) trace.scenario().push_back(entry.scenario);
      expected_seq = sample.seq() + 1;
      have_expected = true;
      if (trace.samples().size() == kTraceBatch) {
        flush();
        last_flush = std::chrono::steady_clock::now();
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (!trace.samples().empty() && now - last_flush > std::chrono::milliseconds(50)) {
      flush();
      last_flush = now;
    }
    if (!got) {
      if (helpers_stop_.load()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  flush();
  trace_writer_->wait_for_acknowledgments(std::chrono::milliseconds(2000));
}

void PlantNode::stats_thread_main() {
  // A lockstep or paced loop waiting for a stopped controller publishes no tick, yet the plant
  // is alive and guarding: without word from it the supervisor would trip "plant stale" (and
  // land the ball) before it has even counted the controller lost. While the loop has waited
  // longer than kKeepAliveNs, an empty window (no ticks: first = last + 1) says so.
  constexpr std::int64_t kKeepAliveNs = 100'000'000;
  wire::LoopStats stats;
  std::int64_t last_write_ns = 0;
  std::uint64_t levitate_refused = 0;
  while (!helpers_stop_.load()) {
    if (const auto refused = loop_.levitate_refused_after_guard(); refused != levitate_refused) {
      levitate_refused = refused;
      spdlog::warn(
          "plant_server: refused a LEVITATE directive: the guard has landed the object and the "
          "supervisor has not disarmed or re-armed since ({} refused so far); it stays off",
          refused);
    }
    while (stats_ring_->pop(stats)) {
      stats_writer_->write(stats);
      last_write_ns = transport::monotonic_ns();
    }
    const std::int64_t waiting_since = answer_wait_since_ns_.load(std::memory_order_relaxed);
    const std::int64_t now = transport::monotonic_ns();
    if (waiting_since != 0 && now - waiting_since > kKeepAliveNs &&
        now - last_write_ns > kKeepAliveNs) {
      wire::LoopStats alive = stats;
      alive.window_first_seq(stats.window_last_seq() + 1);
      alive.deadline_misses_window(0);
      stats_writer_->write(alive);
      last_write_ns = now;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  while (stats_ring_->pop(stats)) stats_writer_->write(stats);
}

}  // namespace maglev::plant_server
