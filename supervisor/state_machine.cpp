#include "supervisor/state_machine.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "supervisor/names.h"
#include "supervisor/roles.h"
#include "supervisor/wire_bounds.h"

namespace maglev::supervisor {
namespace {

constexpr double kRampToleranceM = 1e-7;  // reference "at target" (0.1 µm)

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, fmt, a, b, c);
  return buffer;
}

bool landed_off(std::uint32_t mode, std::uint32_t flags) {
  return mode == msg::PLANT_MODE_OFF && (flags & msg::SAMPLE_FLAG_LANDED) != 0;
}

}  // namespace

StateMachine::StateMachine(SupervisorConfig config, std::uint64_t first_directive_seq)
    : config_(std::move(config)),
      controllers_(config_.trips.controller_lost_timeout_s),
      gap_out_of_band_(config_.trips.gap_band_duration_s),
      over_current_(config_.trips.over_current_duration_s),
      saturated_(config_.trips.saturation_duration_s) {
  directive_.directive_seq(first_directive_seq == 0 ? 1 : first_directive_seq);
  directive_.plant_mode(msg::PLANT_MODE_OFF);
  directive_.reference_rate_m_s(config_.reference_rate_m_s);
  out_.directive = directive_;  // the first directive is published at start
  out_.state_changed = true;
}

Outputs StateMachine::take_outputs() {
  Outputs taken = std::move(out_);
  out_ = Outputs{};
  return taken;
}

// ---- inputs ---------------------------------------------------------------------------

void StateMachine::on_request(const msg::SupervisorRequest& r, std::int64_t now,
                              const std::string& requester_role) {
  advance_clock(now);
  if (!requester_role.empty() && !role_allows(requester_role, r.action())) {
    return reject(r, "the requester's role '" + requester_role + "' may not ask for " +
                         request_name(r.action()) +
                         " (operators may ask for anything, any other identity for an e-stop, "
                         "viewers for nothing)");
  }
  switch (r.action()) {
    case msg::REQUEST_ARM:
      return arm(r, now);
    case msg::REQUEST_LEVITATE:
      return levitate(r, now);
    case msg::REQUEST_LAND:
      return land(r);
    case msg::REQUEST_ESTOP:
      return estop(r);
    case msg::REQUEST_RESET:
      return reset(r, now);
    case msg::REQUEST_ACTIVATE:
      return activate(r, now);
    case msg::REQUEST_STEP:
      return step(r);
    case msg::REQUEST_DISARM:
      return disarm(r);
    case msg::REQUEST_START_RECORDING:
      out_.recording = Outputs::Recording::kStart;
      return accept(r, "start recording");
    case msg::REQUEST_NOTE: {
      const std::string text = r.text().to_string();
      if (text.empty()) return reject(r, "a note needs a text");
      // The note itself is the answer: recorded with the plant seq and wall time it was taken.
      // Its subject is who wrote it as a reader wants it: under Security the identity (CN
      // first); without, the name the requester gave (the GUID prefix before it is in the
      // recorded request), since 31 characters of a GUID prefix tell a reader nothing.
      std::string who = r.requester().to_string();
      const auto label = who.find(" '");
      if (requester_role.empty() && label != std::string::npos && who.back() == '\'') {
        who = who.substr(label + 2, who.size() - label - 3);
      }
      return emit(msg::EVENT_NOTE, text, who, r.request_id());
    }
    case msg::REQUEST_STOP_RECORDING:
      if (config_.recording_required &&
          (state_ == msg::SUPERVISOR_STATE_ARMED || state_ == msg::SUPERVISOR_STATE_LEVITATING)) {
        return reject(r, "recording_required: land and disarm before stopping the recording");
      }
      out_.recording = Outputs::Recording::kStop;
      return accept(r, "stop recording");
    default:
      return reject(r, "unknown request action " + std::to_string(r.action()));
  }
}

void StateMachine::on_plant_trace(const msg::PlantTrace& trace, std::int64_t now) {
  advance_clock(now);
  plant_rx_wall_ns_ = now;
  for (const auto& sample : trace.samples()) on_plant_sample(sample, now);
  if (!trace.samples().empty()) plant_seq_.on_seq(trace.samples().back().seq(), now);
}

void StateMachine::on_plant_sample(const msg::PlantSample& s, std::int64_t now) {
  advance_clock(now);
  plant_rx_wall_ns_ = now;
  have_sample_ = true;
  last_plant_seq_ = s.seq();
  last_plant_mode_ = s.plant_mode();
  last_flags_ = s.flags();

  if (switch_pending_) {
    const bool switched = s.active_controller_key() == directive_.active_controller_key();
    const bool overdue = s.seq() > directive_.switch_at_seq() + 2 * config_.switch_lead_ticks;
    if (switched && s.seq() != directive_.switch_at_seq()) {
      // The plant switches at the next tick when the announced one has passed: say so.
      emit(msg::EVENT_INFO,
           "switch to '" + directive_.active_controller_id().to_string() + "' happened at seq " +
               std::to_string(s.seq()) + ", not at the announced " +
               std::to_string(directive_.switch_at_seq()) + " (directive arrived late)");
    }
    if (switched || overdue) switch_pending_ = false;
  }
  if (!ramp_done_ && state_ == msg::SUPERVISOR_STATE_LEVITATING) {
    bool at_target = true;
    const auto n = std::min<std::uint32_t>(s.channel_count(), msg::MAX_CHANNELS);
    for (std::uint32_t c = 0; c < n; ++c) {
      at_target =
          at_target && std::abs(s.reference_m()[c] - reference_target_m_) <= kRampToleranceM;
    }
    ramp_done_ = at_target && n > 0;
  }
  check_sample_trips(s);

  const bool landed = landed_off(s.plant_mode(), s.flags());
  if (state_ == msg::SUPERVISOR_STATE_LANDING && landed) {
    transition(msg::SUPERVISOR_STATE_IDLE, 0, "plant reports OFF and LANDED");
    set_plant_mode(msg::PLANT_MODE_OFF);
  } else if (state_ == msg::SUPERVISOR_STATE_LEVITATING && landed && !trips_.empty()) {
    // After a failover the plant's guard may still have landed the object itself.
    transition(msg::SUPERVISOR_STATE_IDLE, 0, "plant guard landed the object");
    set_plant_mode(msg::PLANT_MODE_OFF);
  }
}

void StateMachine::on_plant_info(const msg::PlantInfo& info, std::int64_t now) {
  advance_clock(now);
  plant_.known = true;
  plant_.channel_count = std::clamp<std::uint32_t>(info.channel_count(), 1, msg::MAX_CHANNELS);
  plant_.operating_gap_m = info.operating_gap_m();
  plant_.gap_min_m = info.gap_min_m();
  plant_.gap_max_m = info.gap_max_m();
  plant_.current_max_a = info.current_max_a();
  if (info.sample_period_s() > 0.0) plant_seq_.set_nominal_rate(1.0 / info.sample_period_s());
}

void StateMachine::report_refusals(const msg::LoopStats& stats, const std::string& who,
                                   bool is_me) {
  // At most one event a second of each kind, with what was refused since the last one: a forger
  // keeps the counter moving at the loop's rate.
  constexpr std::int64_t kEvery = 1'000'000'000;
  const std::uint32_t key = stats.last_refused_key();
  const std::string id = key == 0 ? std::string() : controllers_.id_of_key(key);
  const std::string named = id.empty() ? format("key 0x%08x", key) : "'" + id + "'";
  const std::string from = who.empty() ? std::string("another participant") : who;
  auto report = [&](RefusalReport& r, std::uint64_t total, const std::string& subject,
                    const std::string& what) {
    if (total < r.reported) r.reported = 0;  // a restarted plant counts from 0
    if (total == r.reported || now_wall_ns_ - r.last_event_ns < kEvery) return;
    emit(msg::EVENT_REFUSED_BY_PLANT,
         "plant refused " + std::to_string(total - r.reported) + " " + what + " (last from " +
             from + ")",
         subject);
    r.reported = total;
    r.last_event_ns = now_wall_ns_;
  };
  report(refused_commands_, stats.commands_refused_not_owner(), id.empty() ? named : id,
         "command(s) for " + named + ": that key belongs to another participant");
  report(refused_claims_, stats.claims_refused(), id.empty() ? named : id,
         "claim(s) of " + named + ": a second process announces that controller");
  report(refused_directives_, stats.directives_refused(), "supervisor",
         std::string("directive(s) or heartbeat(s) not from the supervisor it is bound to") +
             (is_me ? ": THIS supervisor is refused, another one directs the rig" : ""));
}

void StateMachine::on_loop_stats(const msg::LoopStats& stats, std::int64_t now,
                                 const std::string& refused_who, bool refused_is_this_supervisor) {
  advance_clock(now);
  plant_rx_wall_ns_ = now;
  report_refusals(stats, refused_who, refused_is_this_supervisor);
  if (state_ != msg::SUPERVISOR_STATE_LEVITATING) return;
  if (stats.window_last_seq() < stats.window_first_seq()) return;
  const auto ticks = stats.window_last_seq() - stats.window_first_seq() + 1;
  const double rate =
      static_cast<double>(stats.deadline_misses_window()) / static_cast<double>(ticks);
  if (rate > config_.trips.deadline_miss_rate) {
    trip(msg::TRIP_DEADLINE_MISS_RATE, "plant",
         std::to_string(stats.deadline_misses_window()) + " deadline misses in " +
             std::to_string(ticks) + " ticks" +
             format(" (%.3g > %.3g per tick)", rate, config_.trips.deadline_miss_rate));
  }
}

void StateMachine::on_controller_status(const msg::ControllerStatus& status, std::int64_t now) {
  advance_clock(now);
  const StatusVerdict verdict = controllers_.update(status, now);
  const std::string id = status.controller_id().to_string();
  if (verdict.kind == StatusVerdict::kRefusedDuplicate) {
    // Once per process: it reports at 10 Hz until it notices and exits.
    if (refused_duplicates_.emplace(id, verdict.other_origin).second) {
      emit(msg::EVENT_DUPLICATE_CONTROLLER,
           "duplicate controller id '" + id + "': refused the process at " + verdict.other_origin +
               ", keeping the one at " + verdict.holder_origin,
           id);
    }
    return;
  }
  if (verdict.kind == StatusVerdict::kTakenOver) {
    emit(msg::EVENT_INFO,
         "controller '" + id + "' is now the process at " + verdict.holder_origin +
             (verdict.previous_lost ? " (the one at " + verdict.other_origin + " was lost)"
                                    : ", whose claim is older than the one at " +
                                          verdict.other_origin + "'s; that one must yield"),
         id);
  }
  refresh_live_keys(now);
}

void StateMachine::on_recording_started(const std::string& path, std::int64_t now) {
  advance_clock(now);
  recording_ = true;
  out_.state_changed = true;
  emit(msg::EVENT_INFO, "recording to " + path, "recorder");
}

void StateMachine::on_recording_stopped(std::int64_t now) {
  advance_clock(now);
  recording_ = false;
  out_.state_changed = true;
}

void StateMachine::on_recording_failed(const std::string& path, const std::string& error,
                                       std::int64_t now) {
  advance_clock(now);
  recording_ = false;
  recording_error_ = truncated(error, msg::MAX_TEXT_LENGTH);
  out_.state_changed = true;
  const std::string what = "recording " + (path.empty() ? std::string("failed") : path + " failed");
  emit(msg::EVENT_RECORDING_FAILED,
       what + ": " + error +
           (config_.recording_required ? "; recording_required: landing"
                                       : "; the rig goes on unrecorded"),
       "recorder");
  if (config_.recording_required) trip(msg::TRIP_RECORDING_FAILED, "recorder", error);
}

void StateMachine::on_timer(std::int64_t now) {
  advance_clock(now);
  refresh_live_keys(now);
  if (state_ != msg::SUPERVISOR_STATE_IDLE && !plant_fresh(now)) {
    const double age =
        plant_rx_wall_ns_ ? static_cast<double>(now - *plant_rx_wall_ns_) * 1e-9 : -1.0;
    trip(msg::TRIP_PLANT_STALE, "plant",
         age < 0 ? std::string("no plant data received")
                 : format("no plant/trace or plant/stats for %.2f s (> %.2f s)", age,
                          config_.trips.plant_stale_timeout_s));
  }
  if (state_ == msg::SUPERVISOR_STATE_LEVITATING && !controllers_.alive(active_id(), now)) {
    const auto age = controllers_.age_ns(active_id(), now);
    trip(msg::TRIP_CONTROLLER_LOST, active_id(),
         format("no controller/status for %.2f s (> %.2f s)",
                age ? static_cast<double>(*age) * 1e-9 : 0.0,
                config_.trips.controller_lost_timeout_s));
  } else if (const ControllerRecord* active = controllers_.find(active_id());
             state_ == msg::SUPERVISOR_STATE_LEVITATING && active != nullptr &&
             active->state == msg::CONTROLLER_STATE_FAULT) {
    // Its host no longer trusts the law (it threw, overran, allocated under the check, produced
    // or received non-finite values): act now, on the backup if there is one, rather than after
    // the plant's hold ticks.
    trip(msg::TRIP_CONTROLLER_LOST, active_id(),
         "reports FAULT: its host stopped trusting the law (the controller's log says why)");
  }
}

// ---- requests -------------------------------------------------------------------------

void StateMachine::accept(const msg::SupervisorRequest& r, const std::string& text) {
  emit(msg::EVENT_OPERATOR_ACTION, request_name(r.action()) + ": " + text,
       r.requester().to_string(), r.request_id());
}

void StateMachine::reject(const msg::SupervisorRequest& r, const std::string& reason) {
  emit(msg::EVENT_REQUEST_REJECTED, request_name(r.action()) + " rejected: " + reason,
       r.requester().to_string(), r.request_id());
}

void StateMachine::arm(const msg::SupervisorRequest& r, std::int64_t now) {
  if (state_ != msg::SUPERVISOR_STATE_IDLE)
    return reject(r, "state is " + state_name(state_) + ", not IDLE");
  if (!trips_.empty()) {
    return reject(r, std::to_string(trips_.size()) + " trip(s) latched (first: " +
                         trip_cause_name(trips_.front().cause()) + "); reset first");
  }
  if (!plant_.known) return reject(r, "no plant/info received from the plant");
  if (!plant_fresh(now)) return reject(r, "plant samples are not fresh");
  if (config_.recording_required && !recording_) {
    return reject(r, "recording_required and nothing is being recorded" +
                         (recording_error_.empty() ? std::string("; start a recording first")
                                                   : " (" + recording_error_ + ")"));
  }
  if (auto why =
          controllers_.unfit_reason(config_.default_controller, now, false, plant_channels())) {
    return reject(r, "default " + *why);
  }
  accept(r, "arm with controller '" + config_.default_controller + "'");
  transition(msg::SUPERVISOR_STATE_ARMED, r.request_id(), "arm request");
  directive_.active_controller_id(config_.default_controller);
  directive_.active_controller_key(transport::controller_key(config_.default_controller));
  directive_.switch_at_seq(last_plant_seq_ + 1);
  set_plant_mode(msg::PLANT_MODE_ARMED);
}

void StateMachine::levitate(const msg::SupervisorRequest& r, std::int64_t now) {
  if (state_ != msg::SUPERVISOR_STATE_ARMED) {
    return reject(r, "state is " + state_name(state_) + ", not ARMED");
  }
  if (!plant_fresh(now)) return reject(r, "plant samples are not fresh");
  if (auto why = controllers_.unfit_reason(active_id(), now, true, plant_channels()))
    return reject(r, "active " + *why);
  accept(r, format("levitate at %.6g m", operating_gap_m()));
  transition(msg::SUPERVISOR_STATE_LEVITATING, r.request_id(), "levitate request");
  gap_out_of_band_.reset();
  set_reference(operating_gap_m(), config_.reference_rate_m_s);
  directive_.plant_mode(msg::PLANT_MODE_LEVITATE);
  bump_directive();
}

void StateMachine::land(const msg::SupervisorRequest& r) {
  if (state_ != msg::SUPERVISOR_STATE_LEVITATING) {
    return reject(r, "state is " + state_name(state_) + ", not LEVITATING");
  }
  accept(r, "land");
  begin_landing(r.request_id(), "land request");
}

void StateMachine::estop(const msg::SupervisorRequest& r) {
  accept(r, "emergency stop");
  const std::string who =
      r.requester().to_string().empty() ? "operator" : r.requester().to_string();
  trip(msg::TRIP_ESTOP, who, "emergency stop requested by " + who);
}

void StateMachine::reset(const msg::SupervisorRequest& r, std::int64_t now) {
  if (state_ == msg::SUPERVISOR_STATE_LEVITATING || state_ == msg::SUPERVISOR_STATE_ARMED) {
    return reject(r, "state is " + state_name(state_) + "; reset needs the plant landed and OFF");
  }
  if (state_ != msg::SUPERVISOR_STATE_IDLE && !plant_de_energised(now)) {
    return reject(r, "plant is not landed/OFF (plant mode " + plant_mode_name(last_plant_mode_) +
                         (plant_fresh(now) ? "" : ", plant data stale") + ")");
  }
  accept(r, "reset " + std::to_string(trips_.size()) + " latched trip(s)");
  trips_.clear();
  tripped_.clear();
  recording_error_.clear();
  out_.state_changed = true;
  if (state_ != msg::SUPERVISOR_STATE_IDLE) {
    transition(msg::SUPERVISOR_STATE_IDLE, r.request_id(), "reset");
    set_plant_mode(msg::PLANT_MODE_OFF);
  }
}

void StateMachine::activate(const msg::SupervisorRequest& r, std::int64_t now) {
  const std::string id = r.argument().to_string();
  if (state_ != msg::SUPERVISOR_STATE_ARMED && state_ != msg::SUPERVISOR_STATE_LEVITATING) {
    return reject(r, "state is " + state_name(state_) + ", not ARMED or LEVITATING");
  }
  if (id.empty()) return reject(r, "no controller id given");
  if (id == active_id()) return reject(r, "controller '" + id + "' is already active");
  if (auto why = controllers_.unfit_reason(id, now, true, plant_channels())) return reject(r, *why);
  accept(r, "activate '" + id + "'");
  switch_to(id, r.request_id(), "operator request");
}

void StateMachine::step(const msg::SupervisorRequest& r) {
  if (state_ != msg::SUPERVISOR_STATE_LEVITATING) {
    return reject(r, "state is " + state_name(state_) + ", not LEVITATING");
  }
  const double target = operating_gap_m() + r.value();
  if (!std::isfinite(target)) return reject(r, "step value is not finite");
  if (plant_.gap_max_m > plant_.gap_min_m &&
      (target <= plant_.gap_min_m || target >= plant_.gap_max_m)) {
    return reject(r, format("target %.6g m outside the rig's gap range (%.6g, %.6g) m", target,
                            plant_.gap_min_m, plant_.gap_max_m));
  }
  accept(r, format("reference step %+.6g m to %.6g m", r.value(), target));
  gap_out_of_band_.reset();
  set_reference(target, config_.step_rate_m_s);
  bump_directive();
}

void StateMachine::disarm(const msg::SupervisorRequest& r) {
  if (state_ != msg::SUPERVISOR_STATE_ARMED) {
    return reject(r, "state is " + state_name(state_) + ", not ARMED");
  }
  accept(r, "disarm");
  transition(msg::SUPERVISOR_STATE_IDLE, r.request_id(), "disarm request");
  set_plant_mode(msg::PLANT_MODE_OFF);
}

// ---- trips ----------------------------------------------------------------------------

void StateMachine::check_sample_trips(const msg::PlantSample& s) {
  const bool energised = state_ == msg::SUPERVISOR_STATE_ARMED ||
                         state_ == msg::SUPERVISOR_STATE_LEVITATING ||
                         state_ == msg::SUPERVISOR_STATE_LANDING;
  if (!energised) {
    gap_out_of_band_.reset();
    over_current_.reset();
    saturated_.reset();
    return;
  }
  const auto n = std::min<std::uint32_t>(s.channel_count(), msg::MAX_CHANNELS);
  const double limit = config_.trips.over_current_a.value_or(plant_.current_max_a);
  // The trip names the lowest-numbered channel over its limit in the sample that fires
  // it (not the largest excess, nor the channel that started the held interval).
  std::optional<std::uint32_t> first_over_current_ch;
  std::optional<std::uint32_t> first_out_of_band_ch;
  for (std::uint32_t c = 0; c < n; ++c) {
    if (!first_over_current_ch && limit > 0.0 && std::abs(s.coil_current_a()[c]) > limit) {
      first_over_current_ch = c;
    }
    if (!first_out_of_band_ch &&
        std::abs(s.gap_m()[c] - s.reference_m()[c]) > config_.trips.gap_band_m) {
      first_out_of_band_ch = c;
    }
  }
  const auto t = s.t_ns();
  const auto ch = [](std::uint32_t c) { return "channel " + std::to_string(c); };
  if (over_current_.update(first_over_current_ch.has_value(), t)) {
    const auto c = *first_over_current_ch;
    trip(msg::TRIP_OVER_CURRENT, ch(c),
         format("|i| = %.4g A > %.4g A for %.3g s", std::abs(s.coil_current_a()[c]), limit,
                over_current_.held_s(t)));
  }
  if (saturated_.update((s.flags() & msg::SAMPLE_FLAG_CLAMPED) != 0, t)) {
    trip(msg::TRIP_SATURATION, "plant",
         format("voltage clamped to the rig limit for %.3g s (> %.3g s)", saturated_.held_s(t),
                config_.trips.saturation_duration_s));
  }
  const bool band_armed = state_ == msg::SUPERVISOR_STATE_LEVITATING && ramp_done_;
  if (gap_out_of_band_.update(band_armed && first_out_of_band_ch.has_value(), t)) {
    const auto c = *first_out_of_band_ch;
    trip(msg::TRIP_GAP_OUT_OF_BAND, ch(c),
         format("|gap - reference| = %.4g m > %.4g m for %.3g s",
                std::abs(s.gap_m()[c] - s.reference_m()[c]), config_.trips.gap_band_m,
                gap_out_of_band_.held_s(t)));
  }
  const bool guard = s.plant_mode() == msg::PLANT_MODE_FALLBACK ||
                     (s.flags() & msg::SAMPLE_FLAG_GUARD_ACTIVE) != 0;
  if (state_ == msg::SUPERVISOR_STATE_LEVITATING && guard && !switch_pending_) {
    trip(msg::TRIP_CONTROLLER_LOST, active_id(),
         "plant reports " +
             std::string(s.plant_mode() == msg::PLANT_MODE_FALLBACK ? "PLANT_MODE_FALLBACK"
                                                                    : "SAMPLE_FLAG_GUARD_ACTIVE") +
             " at seq " + std::to_string(s.seq()) + ": its local guard took over");
  }
}

bool StateMachine::can_fail_over(std::int64_t now) const {
  return config_.backup_controller && *config_.backup_controller != active_id() &&
         !controllers_.unfit_reason(*config_.backup_controller, now, true, plant_channels());
}

void StateMachine::advance_clock(std::int64_t now) {
  now_wall_ns_ = now;
  const std::int64_t silent_ns = now - latest_input_ns_;
  const bool first = latest_input_ns_ == 0;
  latest_input_ns_ = std::max(latest_input_ns_, now);
  const double limit_s = config_.trips.plant_stale_timeout_s;
  if (first || static_cast<double>(silent_ns) * 1e-9 <= limit_s) return;
  // Its own view is stale: samples, statuses and the heartbeat it should have sent all stopped
  // together, and the plant's guard lands on the lost heartbeat. Say so before any buffered
  // input judges a peer (a plant "stale", a controller "lost") or re-sends the old directive.
  const std::string what = format(
      "the supervisor ran nothing for %.2f s (> %.2f s): stopped or starved, its heartbeat too",
      static_cast<double>(silent_ns) * 1e-9, limit_s);
  if (state_ == msg::SUPERVISOR_STATE_LEVITATING) {
    trip(msg::TRIP_SUPERVISOR_STALLED, "supervisor", what + "; the plant's guard lands");
  } else {
    emit(msg::EVENT_INFO, what, "supervisor");
  }
}

void StateMachine::trip(std::uint32_t cause, const std::string& subject,
                        const std::string& detail) {
  // A subject latches as the wire carries it (cut to MAX_ID_LENGTH), and trips beyond the
  // latched list's bound are remembered too: either way a repeat, or a condition that
  // stays held, is announced once and not again on every request or sample.
  const auto wire_subject = truncated(subject, msg::MAX_ID_LENGTH);
  if (!tripped_.emplace(cause, wire_subject).second) return;  // already latched
  msg::Trip t;
  t.cause(cause);
  t.plant_seq(last_plant_seq_);
  t.subject(wire_subject);
  t.detail(truncated(detail, msg::MAX_DETAIL_LENGTH));
  if (trips_.size() < msg::MAX_LATCHED_TRIPS) trips_.push_back(t);
  out_.state_changed = true;
  emit(msg::EVENT_TRIP, trip_cause_name(cause) + " (" + subject + "): " + detail, subject, 0,
       cause);

  if (cause == msg::TRIP_ESTOP) {
    if (state_ != msg::SUPERVISOR_STATE_ESTOP) transition(msg::SUPERVISOR_STATE_ESTOP, 0, "e-stop");
    set_plant_mode(msg::PLANT_MODE_ESTOP);
    return;
  }
  if (state_ == msg::SUPERVISOR_STATE_LEVITATING) {
    if (cause == msg::TRIP_CONTROLLER_LOST && can_fail_over(now_wall_ns_)) {
      emit(msg::EVENT_INFO,
           "failover from '" + subject + "' to backup '" + *config_.backup_controller + "'",
           *config_.backup_controller);
      switch_to(*config_.backup_controller, 0, "failover (" + detail + ")", /*urgent=*/true);
      return;
    }
    transition(msg::SUPERVISOR_STATE_TRIPPED, 0, trip_cause_name(cause));
    begin_landing(0, "trip: " + trip_cause_name(cause));
  } else if (state_ == msg::SUPERVISOR_STATE_ARMED) {
    // Nothing levitates yet: the safe state is simply de-energised.
    transition(msg::SUPERVISOR_STATE_TRIPPED, 0, trip_cause_name(cause));
    transition(msg::SUPERVISOR_STATE_IDLE, 0, "trip while armed: de-energise");
    set_plant_mode(msg::PLANT_MODE_OFF);
  }
  // TRIPPED, LANDING, ESTOP, IDLE: already heading to or in a safe state; latch only.
}

// ---- effects --------------------------------------------------------------------------

void StateMachine::transition(std::uint32_t to, std::uint64_t request_id, const std::string& why) {
  const auto from = state_;
  state_ = to;
  out_.state_changed = true;
  emit(msg::EVENT_STATE_CHANGE, state_name(from) + " -> " + state_name(to) + " (" + why + ")", {},
       request_id);
}

void StateMachine::begin_landing(std::uint64_t request_id, const std::string& why) {
  transition(msg::SUPERVISOR_STATE_LANDING, request_id, why);
  if (last_plant_mode_ == msg::PLANT_MODE_FALLBACK) {
    // Commanding LAND would hand the coils back to the (lost) active controller.
    emit(msg::EVENT_INFO, "plant is in FALLBACK: its local guard lands the object");
    return;
  }
  set_reference(plant_.gap_max_m > 0.0 ? plant_.gap_max_m : reference_target_m_,
                config_.reference_rate_m_s);
  set_plant_mode(msg::PLANT_MODE_LAND);
}

void StateMachine::switch_to(const std::string& id, std::uint64_t request_id,
                             const std::string& why, bool urgent) {
  // An operator's switch is announced switch_lead_ticks ahead, so it lands on one exact tick. A
  // failover is urgent: the active law is silent or untrusted, the plant is holding its last
  // command and its guard lands after hold_ticks, so the backup (tracking all along) takes the
  // next tick the plant can give it: a seq the plant has passed already means "at once".
  const auto at =
      urgent ? last_plant_seq_ + 1
             : std::max(last_plant_seq_, plant_seq_.at(now_wall_ns_)) + config_.switch_lead_ticks;
  directive_.active_controller_id(id);
  directive_.active_controller_key(transport::controller_key(id));
  directive_.switch_at_seq(at);
  switch_pending_ = true;
  bump_directive();
  out_.state_changed = true;
  emit(msg::EVENT_SWITCH, "switch to '" + id + "' at seq " + std::to_string(at) + " (" + why + ")",
       id, request_id);
}

void StateMachine::set_plant_mode(std::uint32_t mode) {
  directive_.plant_mode(mode);
  bump_directive();
}

void StateMachine::set_reference(double target_m, double rate_m_s) {
  reference_target_m_ = target_m;
  ramp_done_ = false;
  for (std::uint32_t c = 0; c < msg::MAX_CHANNELS; ++c) {
    directive_.reference_target_m()[c] = c < plant_.channel_count ? target_m : 0.0;
  }
  directive_.reference_rate_m_s(rate_m_s);
}

void StateMachine::bump_directive() {
  directive_.directive_seq(directive_.directive_seq() + 1);
  out_.directive = directive_;
}

void StateMachine::refresh_live_keys(std::int64_t now) {
  auto keys = controllers_.live_keys(now);
  if (keys != directive_.lockstep_wait_keys()) {
    directive_.lockstep_wait_keys(std::move(keys));
    bump_directive();
  }
}

void StateMachine::emit(std::uint32_t kind, const std::string& text, const std::string& subject,
                        std::uint64_t request_id, std::uint32_t trip_cause) {
  msg::SupervisorEvent e;
  e.event_seq(++event_seq_);
  e.plant_seq(last_plant_seq_);
  e.request_id(request_id);
  e.wall_ns(now_wall_ns_);
  e.kind(kind);
  e.trip_cause(trip_cause);
  e.subject(truncated(subject, msg::MAX_ID_LENGTH));
  e.text(truncated(text, msg::MAX_TEXT_LENGTH));
  out_.events.push_back(e);
}

// ---- queries --------------------------------------------------------------------------

bool StateMachine::plant_fresh(std::int64_t now) const {
  return plant_rx_wall_ns_ &&
         now - *plant_rx_wall_ns_ <=
             static_cast<std::int64_t>(config_.trips.plant_stale_timeout_s * 1e9);
}

bool StateMachine::plant_de_energised(std::int64_t now) const {
  return have_sample_ && plant_fresh(now) &&
         (last_plant_mode_ == msg::PLANT_MODE_OFF || last_plant_mode_ == msg::PLANT_MODE_ESTOP);
}

double StateMachine::operating_gap_m() const {
  return config_.operating_gap_m.value_or(plant_.operating_gap_m);
}

msg::SupervisorState StateMachine::state_message(std::uint64_t heartbeat,
                                                 const std::string& recording_path) const {
  msg::SupervisorState s;
  s.heartbeat(heartbeat);
  s.state(state_);
  s.active_controller_id(directive_.active_controller_id());
  s.last_plant_seq(last_plant_seq_);
  s.latched_trips(trips_);
  s.recording_path(truncated(recording_path, msg::MAX_TEXT_LENGTH));
  s.recording_error(recording_error_);
  return s;
}

}  // namespace maglev::supervisor
