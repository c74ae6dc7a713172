#include "controller_node/controller_host.h"

#include <cmath>
#include <cstdio>
#include <span>
#include <stdexcept>

#include "transport/loop_clock.h"

namespace maglev::controller_node {
namespace {

bool all_finite(const std::array<double, wire::MAX_CHANNELS>& values, int count) {
  for (int c = 0; c < count; ++c) {
    if (!std::isfinite(values[static_cast<std::size_t>(c)])) return false;
  }
  return true;
}

}  // namespace

ControllerHost::ControllerHost(std::unique_ptr<core::Controller> controller, std::string_view id,
                               Clock clock, HostOptions options)
    : controller_(std::move(controller)),
      id_(id),
      key_(transport::controller_key(id)),
      clock_(clock != nullptr ? clock : &transport::monotonic_ns),
      options_(options) {
  if (controller_ == nullptr) throw std::invalid_argument("ControllerHost: no controller");
  const int channels = controller_->channel_count();
  if (channels < 1 || channels > core::kMaxChannels) {
    throw std::invalid_argument("ControllerHost: controller has " + std::to_string(channels) +
                                " channels, the wire carries 1.." +
                                std::to_string(core::kMaxChannels));
  }
  command_.controller_key(key_);
  command_.channel_count(static_cast<std::uint32_t>(channels));
  publish_state();
}

const wire::VoltageCommand* ControllerHost::on_sample(const wire::PlantSample& sample,
                                                      std::int64_t received_ns) {
  const wire::VoltageCommand* command = process(sample, received_ns);
  publish_state();
  serve_histogram_swap();
  return command;
}

void ControllerHost::fault(HostEvent event) {
  state_ = HostState::kFault;
  shadow_ok_ = false;
  tracking_ = false;
  events_.fetch_or(event, std::memory_order_relaxed);
}

void ControllerHost::latch(LatchedFault why, HostEvent event, const char* detail) {
  latched_ = why;
  std::snprintf(fault_detail_.data(), fault_detail_.size(), "%s", detail);
  // The detail is published before the event bit, so a status thread that sees the bit (and then
  // collects) reads it whole.
  latched_fault_.store(static_cast<std::uint32_t>(why), std::memory_order_release);
  state_ = HostState::kFault;
  shadow_ok_ = false;
  tracking_ = false;
  events_.fetch_or(event, std::memory_order_release);
}

bool ControllerHost::run_law() {
  const AllocationProbe* probe = options_.allocation_probe;
  long allocations_before = 0;
  if (probe != nullptr) {
    probe->arm();
    allocations_before = probe->count();
  }
  const std::int64_t started_ns = clock_();
  step_started_ns_.store(started_ns, std::memory_order_relaxed);
  bool threw = false;
  try {
    // PROTOCOL.md: track every tick, active or standby, before computing the answer.
    controller_->track(signals_);
    voltage_v_.fill(0.0);
    controller_->step(signals_,
                      std::span<double>(voltage_v_.data(),
                                        static_cast<std::size_t>(controller_->channel_count())));
  } catch (const std::exception& e) {
    // A law is code the host did not write (a plugin): whatever state it left is not to be
    // trusted, so the controller stops answering for good.
    threw = true;
    latch(LatchedFault::kThrew, kEventLawThrew, e.what());
  } catch (...) {
    threw = true;
    latch(LatchedFault::kThrew, kEventLawThrew, "an exception that is not a std::exception");
  }
  const std::int64_t law_ns = clock_() - started_ns;
  step_started_ns_.store(0, std::memory_order_relaxed);
  if (probe != nullptr) {
    const long allocations = probe->count() - allocations_before;
    probe->disarm();
    if (allocations > 0 && !threw) {
      counters_.law_allocations += static_cast<std::uint64_t>(allocations);
      char detail[96];
      std::snprintf(detail, sizeof detail, "%ld heap allocation(s) in one track() + step()",
                    allocations);
      latch(LatchedFault::kAllocated, kEventLawAllocated, detail);
    }
  }
  if (threw || latched_ != LatchedFault::kNone) return false;
  if (law_ns > options_.compute_budget_ns) {
    ++counters_.steps_over_budget;
    if (++overruns_in_a_row_ >= options_.overruns_to_fault) {
      char detail[128];
      std::snprintf(detail, sizeof detail,
                    "%d steps in a row over the compute budget of %.1f us (the last took %.1f us)",
                    overruns_in_a_row_, static_cast<double>(options_.compute_budget_ns) * 1e-3,
                    static_cast<double>(law_ns) * 1e-3);
      latch(LatchedFault::kOverBudget, kEventOverBudget, detail);
      return false;
    }
  } else {
    overruns_in_a_row_ = 0;
  }
  return true;
}

bool ControllerHost::accept_seq(std::uint64_t seq) {
  if (have_seq_) {
    const std::uint64_t last = counters_.last_sample_seq;
    if (seq == last) {
      // Answering twice would give the plant two commands for one sample.
      ++counters_.samples_duplicate;
      events_.fetch_or(kEventDuplicate, std::memory_order_relaxed);
      return false;
    }
    if (seq < last) {
      // The plant restarted its clock: the law's history belongs to another run.
      controller_->reset();
      ++counters_.plant_restarts;
      events_.fetch_or(kEventPlantRestart, std::memory_order_relaxed);
    } else if (seq > last + 1) {
      counters_.samples_skipped += seq - last - 1;
      events_.fetch_or(kEventSeqGap, std::memory_order_relaxed);
    }
  }
  have_seq_ = true;
  counters_.last_sample_seq = seq;
  return true;
}

bool ControllerHost::accept_sample(const wire::PlantSample& sample) {
  const int channels = controller_->channel_count();
  if (sample.channel_count() != static_cast<std::uint32_t>(channels)) {
    ++counters_.samples_rejected;
    fault(kEventChannelMismatch);
    return false;
  }
  if (!all_finite(sample.gap_m(), channels) || !all_finite(sample.coil_current_a(), channels) ||
      !all_finite(sample.reference_m(), channels) ||
      !all_finite(sample.applied_voltage_v(), channels)) {
    // Feeding NaN to the law would poison its state; skip the tick instead.
    ++counters_.samples_rejected;
    fault(kEventInputNotFinite);
    return false;
  }
  return true;
}

void ControllerHost::load_signals(const wire::PlantSample& sample) {
  const auto channels = static_cast<std::size_t>(controller_->channel_count());
  signals_.channel_count = static_cast<int>(channels);
  signals_.seq = sample.seq();
  signals_.t_s = static_cast<double>(sample.t_ns()) * 1e-9;
  for (std::size_t c = 0; c < core::kMaxChannels; ++c) {
    const bool used = c < channels;
    signals_.gap_m[c] = used ? sample.gap_m()[c] : 0.0;
    signals_.coil_current_a[c] = used ? sample.coil_current_a()[c] : 0.0;
    signals_.reference_m[c] = used ? sample.reference_m()[c] : 0.0;
    signals_.applied_voltage_v[c] = used ? sample.applied_voltage_v()[c] : 0.0;
  }
}

bool ControllerHost::compute_voltage() {
  const auto channels = static_cast<std::size_t>(controller_->channel_count());
  if (!run_law()) return false;

  const core::VoltageLimits& limits = controller_->voltage_limits();
  bool clamped = false;
  for (std::size_t c = 0; c < channels; ++c) {
    const double requested = voltage_v_[c];
    if (!std::isfinite(requested)) {
      // Never let a non-finite voltage out; restart the law from the plant's state next tick.
      ++counters_.commands_withheld;
      controller_->reset();
      fault(kEventOutputNotFinite);
      return false;
    }
    voltage_v_[c] = limits.clamp(requested);
    clamped = clamped || voltage_v_[c] != requested;
  }
  if (clamped) ++counters_.commands_clamped;
  return true;
}

const wire::VoltageCommand* ControllerHost::emit_command(const wire::PlantSample& sample,
                                                         std::int64_t received_ns) {
  const bool active = sample.active_controller_key() == key_;
  state_ = active ? HostState::kActive : HostState::kStandby;
  tracking_ = true;
  shadow_ok_ = true;  // finite and, after the clamp, within limits

  command_.sample_seq(sample.seq());
  for (std::size_t c = 0; c < core::kMaxChannels; ++c) command_.voltage_v()[c] = voltage_v_[c];
  command_.flags((active ? wire::COMMAND_FLAG_ACTIVE : 0u) | wire::COMMAND_FLAG_TRACKING);
  const std::int64_t compute_ns = clock_() - received_ns;
  command_.compute_ns(compute_ns);
  compute_histograms_[static_cast<std::size_t>(active_histogram_)].record(compute_ns);
  ++counters_.commands_sent;
  return &command_;
}

const wire::VoltageCommand* ControllerHost::process(const wire::PlantSample& sample,
                                                    std::int64_t received_ns) {
  ++counters_.samples_received;
  if (!accept_seq(sample.seq())) return nullptr;
  if (latched_ != LatchedFault::kNone) {
    // The counters keep following the plant so the status shows the controller is alive and
    // silent, which is what the supervisor and the operator need to see.
    state_ = HostState::kFault;
    return nullptr;
  }
  if (!accept_sample(sample)) return nullptr;
  load_signals(sample);
  if (!compute_voltage()) return nullptr;
  return emit_command(sample, received_ns);
}

void ControllerHost::publish_state() {
  PublishedState state;
  state.counters = counters_;
  state.state = state_;
  state.tracking = tracking_;
  state.shadow_ok = shadow_ok_;
  for (std::size_t c = 0; c < core::kMaxChannels; ++c) {
    state.last_voltage_v[c] = command_.voltage_v()[c];
  }
  published_.store(state);
}

void ControllerHost::serve_histogram_swap() {
  if (swap_state_.load(std::memory_order_acquire) != 1) return;
  retired_histogram_ = active_histogram_;
  active_histogram_ ^= 1;
  swap_state_.store(2, std::memory_order_release);
}

bool ControllerHost::collect(HostSnapshot& out) {
  bool refreshed = false;
  if (swap_state_.load(std::memory_order_acquire) == 2) {
    transport::LatencyHistogram& window =
        compute_histograms_[static_cast<std::size_t>(retired_histogram_)];
    out.compute_samples = window.count();
    out.compute_p50_ns = window.percentile_ns(0.50);
    out.compute_p99_ns = window.percentile_ns(0.99);
    out.compute_max_ns = window.max_ns();
    window.reset();
    swap_state_.store(0, std::memory_order_release);
    refreshed = true;
  }
  int idle = 0;
  swap_state_.compare_exchange_strong(idle, 1, std::memory_order_acq_rel);

  PublishedState state;
  published_.load(state);
  out.counters = state.counters;
  out.state = state.state;
  out.tracking = state.tracking;
  out.shadow_ok = state.shadow_ok;
  out.last_voltage_v = state.last_voltage_v;
  out.channel_count = controller_->channel_count();
  const auto latched = static_cast<LatchedFault>(latched_fault_.load(std::memory_order_acquire));
  if (latched != LatchedFault::kNone && out.latched_fault == LatchedFault::kNone) {
    out.fault_detail = fault_detail_.data();
  }
  out.latched_fault = latched;
  // A law that never returns cannot report itself; the status thread sees the step's start.
  const std::int64_t started_ns = step_started_ns_.load(std::memory_order_relaxed);
  out.stuck_for_ns = 0;
  if (started_ns != 0) {
    const std::int64_t running_ns = clock_() - started_ns;
    if (running_ns > options_.stuck_after_ns) {
      out.stuck_for_ns = running_ns;
      out.state = HostState::kFault;
      events_.fetch_or(kEventLawStuck, std::memory_order_relaxed);
    }
  }
  return refreshed;
}

}  // namespace maglev::controller_node
