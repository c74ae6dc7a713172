#include "state_machine_fixture.h"

#include <algorithm>

namespace maglev::supervisor::test {

SupervisorConfig test_config(bool with_backup) {
  SupervisorConfig c;
  c.rig = "ball";
  c.default_controller = "pd";
  if (with_backup) c.backup_controller = "servo";
  c.reference_rate_m_s = 0.0;
  c.switch_lead_ticks = 20;
  return c;
}

void StateMachineTest::reset_machine(const SupervisorConfig& config) {
  sm_ = std::make_unique<StateMachine>(config, 1);
  msg::PlantInfo info;
  info.rig("ball");
  info.channel_count(1);
  info.operating_gap_m(kOperatingGapM);
  info.gap_min_m(0.0);
  info.gap_max_m(kSupportGapM);
  info.current_max_a(kCurrentMaxA);
  sm_->on_plant_info(info, wall_ns_);
  collect();
}

void StateMachineTest::collect() {
  auto out = sm_->take_outputs();
  if (out.directive) directives_.push_back(*out.directive);
  events_.insert(events_.end(), out.events.begin(), out.events.end());
}

void StateMachineTest::status(const std::string& id, bool tracking, bool shadow_ok) {
  msg::ControllerStatus s;
  s.controller_id(id);
  s.controller_key(transport::controller_key(id));
  s.tracking(tracking);
  s.shadow_ok(shadow_ok);
  s.channel_count(status_channels_);
  const bool faulted = std::find(faulted_.begin(), faulted_.end(), id) != faulted_.end();
  s.state(faulted ? msg::CONTROLLER_STATE_FAULT : msg::CONTROLLER_STATE_STANDBY);
  s.origin("rig-pc:" + id);
  s.claim_since_wall_ns(kFixtureClaimSinceNs);
  sm_->on_controller_status(s, wall_ns_);
  collect();
}

void StateMachineTest::statuses_if_due() {
  if (wall_ns_ - last_status_ns_ < 100'000'000) return;
  last_status_ns_ = wall_ns_;
  for (const auto& id : alive_) {
    const bool tracking =
        std::find(not_tracking_.begin(), not_tracking_.end(), id) == not_tracking_.end();
    const bool ok = std::find(not_ok_.begin(), not_ok_.end(), id) == not_ok_.end();
    status(id, tracking, ok);
  }
}

void StateMachineTest::run_ticks(int n, PlantOutput out) {
  plant_ = out;
  for (int i = 0; i < n; ++i) feed(next_sample(out));
}

msg::PlantSample StateMachineTest::next_sample(const PlantOutput& out) {
  ++seq_;
  wall_ns_ += kTickNs;
  statuses_if_due();
  msg::PlantSample s;
  s.seq(seq_);
  s.t_ns(static_cast<std::int64_t>(seq_) * kTickNs);
  s.channel_count(1);
  s.gap_m()[0] = out.gap_m;
  s.reference_m()[0] = out.reference_m;
  s.coil_current_a()[0] = out.current_a;
  s.plant_mode(out.mode);
  s.flags(out.flags);
  s.active_controller_key(out.active_key != 0 ? out.active_key
                                              : sm_->directive().active_controller_key());
  return s;
}

void StateMachineTest::feed(const msg::PlantSample& s) {
  sm_->on_plant_sample(s, wall_ns_);
  collect();
  if (s.seq() % 100 == 0) {  // the 10 ms timer
    sm_->on_timer(wall_ns_);
    collect();
  }
}

void StateMachineTest::run_wall(double seconds) {
  const auto end = wall_ns_ + static_cast<std::int64_t>(seconds * 1e9);
  while (wall_ns_ < end) {
    wall_ns_ += 10'000'000;
    statuses_if_due();
    sm_->on_timer(wall_ns_);
    collect();
  }
}

msg::SupervisorEvent StateMachineTest::request(std::uint32_t action, const std::string& argument,
                                               double value, const std::string& text) {
  msg::SupervisorRequest r;
  r.request_id(++request_id_);
  r.action(action);
  r.argument(argument);
  r.value(value);
  r.text(text);
  r.requester("test");
  const auto before = events_.size();
  sm_->on_request(r, wall_ns_, requester_role_);
  collect();
  for (auto i = before; i < events_.size(); ++i) {
    const auto& e = events_[i];
    if (e.request_id() == r.request_id() &&
        (e.kind() == msg::EVENT_OPERATOR_ACTION || e.kind() == msg::EVENT_REQUEST_REJECTED ||
         e.kind() == msg::EVENT_NOTE)) {
      return e;
    }
  }
  ADD_FAILURE() << "no reply to request " << r.request_id();
  return {};
}

void StateMachineTest::bring_to_idle() {
  run_ticks(200, PlantOutput{});
  ASSERT_EQ(sm_->state(), msg::SUPERVISOR_STATE_IDLE);
}

void StateMachineTest::bring_to_armed() {
  bring_to_idle();
  ASSERT_EQ(request(msg::REQUEST_ARM).kind(), msg::EVENT_OPERATOR_ACTION);
  PlantOutput out;
  out.mode = msg::PLANT_MODE_ARMED;
  out.flags = msg::SAMPLE_FLAG_ENERGISED | msg::SAMPLE_FLAG_LANDED;
  run_ticks(100, out);
  ASSERT_EQ(sm_->state(), msg::SUPERVISOR_STATE_ARMED);
}

void StateMachineTest::bring_to_levitating() {
  bring_to_armed();
  ASSERT_EQ(request(msg::REQUEST_LEVITATE).kind(), msg::EVENT_OPERATOR_ACTION);
  PlantOutput out;
  out.mode = msg::PLANT_MODE_LEVITATE;
  out.flags = msg::SAMPLE_FLAG_ENERGISED;
  out.gap_m = kOperatingGapM + 1e-5;
  out.reference_m = kOperatingGapM;
  out.current_a = 0.9;
  run_ticks(500, out);
  ASSERT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LEVITATING);
  ASSERT_TRUE(sm_->latched_trips().empty());
}

std::vector<msg::SupervisorEvent> StateMachineTest::events_of(std::uint32_t kind) const {
  std::vector<msg::SupervisorEvent> found;
  for (const auto& e : events_) {
    if (e.kind() == kind) found.push_back(e);
  }
  return found;
}

const msg::SupervisorEvent* StateMachineTest::last_event(std::uint32_t kind) const {
  for (auto it = events_.rbegin(); it != events_.rend(); ++it) {
    if (it->kind() == kind) return &*it;
  }
  return nullptr;
}

bool StateMachineTest::has_trip(std::uint32_t cause, const std::string& subject) const {
  for (const auto& t : sm_->latched_trips()) {
    if (t.cause() == cause && t.subject().to_string() == subject) return true;
  }
  return false;
}

}  // namespace maglev::supervisor::test
