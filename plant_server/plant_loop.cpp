#include "plant_server/plant_loop.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace maglev::plant_server {

namespace {
// Without a configured safety controller the fallback ramps the held voltage down with
// this time constant: the object drops onto its support instead of being thrown at it.
constexpr double kVoltageDecayTime_s = 0.02;
}  // namespace

PlantLoop::PlantLoop(RigBackend& rig, std::unique_ptr<core::Controller> fallback,
                     const LoopSettings& settings)
    : rig_(rig),
      fallback_(std::move(fallback)),
      settings_(settings),
      channels_(rig.channel_count()) {
  record_.signals.channel_count = channels_;
}

void PlantLoop::accept_directive(const Directive& directive) {
  // The guard finishes its landing before anyone else drives again; only an e-stop
  // overrides it. The supervisor re-arms once the plant reports OFF.
  if (mode_ == PlantMode::kFallback && directive.mode != PlantMode::kEstop) return;
  if (guard_latched_) {
    // After the guard landed the object, a LEVITATE can only be the intent of a supervisor that
    // has not seen the landing yet (one resumed after a stop past its lease re-sends its last
    // directive before it notices): flying again takes an OFF or ARMED first, i.e. a re-arm.
    if (directive.mode == PlantMode::kLevitate) {
      levitate_refused_after_guard_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (directive.mode != PlantMode::kLand) guard_latched_ = false;
  }
  switch (directive.mode) {
    case PlantMode::kOff:
    case PlantMode::kArmed:
    case PlantMode::kEstop:
      mode_ = directive.mode;
      reference_follows_gap_ = true;
      break;
    case PlantMode::kLevitate:
      mode_ = PlantMode::kLevitate;
      reference_follows_gap_ = false;
      reference_target_m_ = directive.reference_target_m;
      reference_rate_m_s_ = directive.reference_rate_m_s;
      break;
    case PlantMode::kLand:
      // Nothing to land on a de-energised plant: a LAND must not wake the coils of an object
      // the guard has already set down (a supervisor resumed after a stop sends one late).
      if (mode_ == PlantMode::kOff || mode_ == PlantMode::kEstop) break;
      mode_ = PlantMode::kLand;
      reference_follows_gap_ = false;
      set_landing_target();
      reference_rate_m_s_ = settings_.guard.landing_rate_m_s;
      landed_ticks_ = 0;
      break;
    case PlantMode::kFallback:
      enter_fallback();
      break;
  }
  if (directive.active_key != active_key_) {
    if (!drives_coils(mode_)) {
      // Nothing is applied yet: the new controller is active at once.
      active_key_ = directive.active_key;
      switch_pending_ = false;
    } else {
      pending_key_ = directive.active_key;
      pending_at_seq_ = directive.switch_at_seq;
      switch_pending_ = true;
    }
  } else {
    switch_pending_ = false;
  }
}

void PlantLoop::set_landing_target() {
  // Beyond the support, so the body is pressed onto it rather than hovering just above.
  for (int c = 0; c < core::kMaxChannels; ++c)
    reference_target_m_[c] = settings_.support_gap_m[c] + settings_.guard.landing_overshoot_m;
}

void PlantLoop::enter_fallback() {
  if (mode_ == PlantMode::kFallback) return;
  mode_ = PlantMode::kFallback;
  guard_latched_ = true;
  ++guard_engagements_;
  record_.guard_engaged = true;
  reference_follows_gap_ = false;
  set_landing_target();
  reference_rate_m_s_ = settings_.guard.landing_rate_m_s;
  landed_ticks_ = 0;
}

void PlantLoop::update_reference() {
  const double max_step = reference_rate_m_s_ * settings_.sample_period_s;
  for (int c = 0; c < channels_; ++c) {
    if (reference_follows_gap_) {
      reference_m_[c] = record_.signals.gap_m[c];
      continue;
    }
    const double error = reference_target_m_[c] - reference_m_[c];
    reference_m_[c] = (reference_rate_m_s_ <= 0.0 || std::abs(error) <= max_step)
                          ? reference_target_m_[c]
                          : reference_m_[c] + std::copysign(max_step, error);
  }
}

bool PlantLoop::read_sample(std::uint64_t k) {
  // An invalid sample (a lost I/O frame) leaves y_{k-1} in the signals; the command computed
  // from it at k+1 is then treated as missed (choose_controller_command).
  core::PlantSignals& s = record_.signals;
  const bool sample_valid = rig_.read(s);
  if (!sample_valid) ++invalid_samples_;
  s.channel_count = channels_;
  s.seq = k;
  s.t_s = static_cast<double>(k) * settings_.sample_period_s;
  return sample_valid;
}

void PlantLoop::take_directive(const Directive& directive) {
  if (directive.directive_seq <= last_directive_seq_) return;
  last_directive_seq_ = directive.directive_seq;
  accept_directive(directive);
}

void PlantLoop::switch_if_due(std::uint64_t k) {
  if (!switch_pending_ || k < pending_at_seq_) return;
  active_key_ = pending_key_;
  switch_pending_ = false;
  record_.switched = true;
  consecutive_misses_ = 0;
}

void PlantLoop::land_without_supervisor(bool supervisor_alive, bool stop_requested) {
  if (controller_drives(mode_) && (!supervisor_alive || stop_requested)) enter_fallback();
}

void PlantLoop::choose_controller_command(std::uint64_t k, const CommandMailbox& mailbox,
                                          core::ChannelArray& u, std::uint32_t& flags) {
  ReceivedCommand command;
  // An answer to a held sample is not applied: it was computed from stale data, so like a
  // missing answer it is replaced by the hold and counts toward hold_ticks.
  bool fresh = previous_sample_valid_ && active_key_ != 0 && mailbox.read(active_key_, command) &&
               command.sample_seq + 1 == k;
  if (fresh) {
    for (int c = 0; c < channels_; ++c) fresh = fresh && std::isfinite(command.voltage_v[c]);
    if (!fresh) ++rejected_invalid_;
  }
  if (fresh) {
    u = command.voltage_v;
    consecutive_misses_ = 0;
    record_.command_applied = true;
    record_.command_received_ns = command.received_ns;
    return;
  }
  u = applied_v_;  // zero-order hold
  ++consecutive_misses_;
  record_.deadline_miss = true;
  flags |= tick_flags::kHolding;
  if (consecutive_misses_ >= settings_.guard.hold_ticks) enter_fallback();
}

void PlantLoop::choose_fallback_command(core::ChannelArray& u) const {
  if (fallback_ && previous_sample_valid_) {
    u = fallback_next_v_;  // computed from a valid y_{k-1}
    return;
  }
  const double decay = std::exp(-settings_.sample_period_s / kVoltageDecayTime_s);
  for (int c = 0; c < channels_; ++c) u[c] = applied_v_[c] * decay;
}

bool PlantLoop::check_touchdown() {
  // A landing ends when the reference has reached the support and the object has rested on
  // it long enough; then the coils are de-energised. Resting is being against the support on
  // every channel, or, once the reference has reached its target beyond the support, not
  // moving: a round touchdown bearing stops a 2-DOF rotor at radius c, short of c on each
  // axis (at 45 degrees, 0.71 c), so its gaps never reach the per-channel support.
  const core::PlantSignals& s = record_.signals;
  bool on_support = true;
  for (int c = 0; c < channels_; ++c) {
    on_support =
        on_support && s.gap_m[c] >= settings_.support_gap_m[c] - settings_.guard.landed_tolerance_m;
  }
  bool pressed = mode_ == PlantMode::kLand || mode_ == PlantMode::kFallback;
  for (int c = 0; pressed && c < channels_; ++c)
    pressed = reference_m_[c] == reference_target_m_[c];
  bool still = pressed && resting_;
  for (int c = 0; still && c < channels_; ++c)
    still = std::abs(s.gap_m[c] - rest_gap_m_[c]) <= settings_.guard.landed_tolerance_m;
  if (pressed && !still) rest_gap_m_ = s.gap_m;  // a new resting window starts here
  resting_ = pressed;
  on_support = on_support || still;
  landed_ticks_ = on_support ? landed_ticks_ + 1 : 0;
  if ((mode_ == PlantMode::kLand || mode_ == PlantMode::kFallback) &&
      landed_ticks_ >= settings_.guard.landed_confirm_ticks) {
    mode_ = PlantMode::kOff;
    reference_follows_gap_ = true;
    switch_pending_ = false;
  }
  return on_support;
}

double PlantLoop::guard_limit(int c, double voltage_v, std::uint32_t& flags) const {
  const double current_a = record_.signals.coil_current_a[c];
  const double clamped = settings_.voltage_limits.clamp(voltage_v);
  if (clamped != voltage_v) flags |= tick_flags::kClamped;
  if (std::abs(current_a) > settings_.current_max_a && clamped * current_a > 0.0) {
    flags |= tick_flags::kClamped;
    return 0.0;  // cut the drive that would push the current further
  }
  return clamped;
}

void PlantLoop::apply_local_limits(core::ChannelArray& u, std::uint32_t& flags) const {
  // Whoever computed u: voltage range, then current.
  for (int c = 0; c < channels_; ++c) u[c] = guard_limit(c, u[c], flags);
  for (int c = channels_; c < core::kMaxChannels; ++c) u[c] = 0.0;
}

void PlantLoop::set_injection(core::Multisine injection) {
  if (!injection.empty()) {
    if (injection.channel() >= channels_) {
      throw std::invalid_argument("PlantLoop: the injection's channel " +
                                  std::to_string(injection.channel()) + " is not on this rig (" +
                                  std::to_string(channels_) + " channel(s))");
    }
    if (std::abs(injection.sample_period_s() - settings_.sample_period_s) >
        1e-12 * settings_.sample_period_s) {
      throw std::invalid_argument("PlantLoop: the injection was built for another sample period");
    }
  }
  injection_ = std::move(injection);
}

void PlantLoop::add_injection(std::uint64_t k, std::uint32_t& flags) {
  record_.injection_v = 0.0;
  if (injection_.empty() || mode_ != PlantMode::kLevitate) return;
  const double d_v = injection_.value_v(k);
  if (d_v == 0.0) return;
  const int c = injection_.channel();
  record_.injection_v = d_v;
  drive_v_[c] = guard_limit(c, applied_v_[c] + d_v, flags);
}

void PlantLoop::shadow_fallback() {
  // The safety controller runs every tick, so that its takeover is bumpless.
  if (!fallback_) return;
  fallback_->track(record_.signals);
  fallback_->step(record_.signals,
                  std::span<double>(fallback_next_v_.data(), static_cast<std::size_t>(channels_)));
}

std::uint32_t PlantLoop::state_flags(bool on_support) const {
  std::uint32_t flags = 0;
  if (energised(mode_)) flags |= tick_flags::kEnergised;
  if (mode_ == PlantMode::kFallback) flags |= tick_flags::kGuardActive;
  if (on_support) flags |= tick_flags::kLanded;
  return flags;
}

const TickRecord& PlantLoop::prepare(std::uint64_t k, const Directive& directive,
                                     const CommandMailbox& mailbox, bool supervisor_alive,
                                     bool stop_requested) {
  record_.deadline_miss = false;
  record_.command_applied = false;
  record_.command_received_ns = 0;
  record_.switched = false;
  record_.guard_engaged = false;
  record_.sample_valid = read_sample(k);
  take_directive(directive);
  switch_if_due(k);
  land_without_supervisor(supervisor_alive, stop_requested);

  core::ChannelArray u{};
  std::uint32_t flags = 0;
  if (controller_drives(mode_)) choose_controller_command(k, mailbox, u, flags);
  if (mode_ == PlantMode::kFallback) choose_fallback_command(u);
  const bool on_support = check_touchdown();
  if (!drives_coils(mode_)) u.fill(0.0);
  apply_local_limits(u, flags);

  update_reference();
  core::PlantSignals& s = record_.signals;
  s.reference_m = reference_m_;
  s.applied_voltage_v = u;
  applied_v_ = u;
  drive_v_ = u;
  add_injection(k, flags);
  shadow_fallback();

  record_.flags = flags | state_flags(on_support);
  record_.mode = mode_;
  // While the guard drives, or nothing does, no controller's command is u_k.
  const bool controller_selected = mode_ == PlantMode::kArmed || controller_drives(mode_);
  record_.active_key = controller_selected ? active_key_ : 0;
  previous_sample_valid_ = record_.sample_valid;
  return record_;
}

void PlantLoop::apply() {
  rig_.write(std::span<const double>(drive_v_.data(), drive_v_.size()));
  rig_.finish_tick(settings_.sample_period_s);
}

void PlantLoop::de_energise() {
  applied_v_.fill(0.0);
  drive_v_.fill(0.0);
  mode_ = PlantMode::kOff;
  rig_.write(std::span<const double>(applied_v_.data(), applied_v_.size()));
}

}  // namespace maglev::plant_server
