#include "supervisor/supervisor_client.h"

#include <unistd.h>

#include <random>
#include <thread>

#include "supervisor/wire_bounds.h"

namespace maglev::supervisor {
namespace {

using transport::QosRole;
namespace topics = transport::topics;

std::uint64_t unique_request_id() {
  std::random_device random;
  std::uint64_t id = (static_cast<std::uint64_t>(random()) << 32) ^ random();
  id ^= static_cast<std::uint64_t>(::getpid()) << 16;
  return id == 0 ? 1 : id;
}

}  // namespace

SupervisorClient::SupervisorClient(transport::Participant& participant, std::string requester)
    : participant_(participant),
      requester_(std::move(requester)),
      state_reader_(participant, topics::kSupervisorState, QosRole::kLatched,
                    [this](const msg::SupervisorState& s, const auto&) { on_state(s); }),
      event_reader_(participant, topics::kSupervisorEvent, QosRole::kEvent,
                    [this](const msg::SupervisorEvent& e, const auto&) { on_event(e); }) {}

void SupervisorClient::on_state(const msg::SupervisorState& s) {
  std::lock_guard lock(mutex_);
  state_ = s;
  changed_.notify_all();
}

void SupervisorClient::on_event(const msg::SupervisorEvent& e) {
  if (e.kind() != msg::EVENT_OPERATOR_ACTION && e.kind() != msg::EVENT_REQUEST_REJECTED &&
      e.kind() != msg::EVENT_NOTE)
    return;
  std::lock_guard lock(mutex_);
  if (pending_request_id_ == 0 || e.request_id() != pending_request_id_) return;
  reply_ = e;
  changed_.notify_all();
}

bool SupervisorClient::find(Clock::duration timeout) {
  const auto deadline = Clock::now() + timeout;
  const auto left = [&] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
  };
  // The supervisor is the process that writes supervisor/event; a request must wait for its
  // reader, not for just any: a maglev-recorder reads supervisor/request too, and a request
  // written when only the recorder matched never reaches the supervisor (the topic is volatile).
  if (!request_writer_) {
    request_writer_ = std::make_unique<transport::Writer<msg::SupervisorRequestPubSubType>>(
        participant_, topics::kSupervisorRequest, QosRole::kRequest);
  }
  if (!event_reader_.wait_for_writers(1, left())) return false;
  for (;;) {
    for (const auto& peer : event_reader_.matched_writer_participants()) {
      if (request_writer_->wait_for_reader_of(peer, std::chrono::milliseconds(0))) return true;
    }
    if (left().count() <= 0) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

SupervisorClient::Reply SupervisorClient::request(std::uint32_t action, const std::string& argument,
                                                  double value, const std::string& text,
                                                  Clock::duration timeout) {
  const auto request_id = unique_request_id();
  {
    std::lock_guard lock(mutex_);
    pending_request_id_ = request_id;
    reply_.reset();
  }
  msg::SupervisorRequest r;
  r.request_id(request_id);
  r.action(action);
  r.value(value);
  r.argument(truncated(argument, msg::MAX_ID_LENGTH));
  r.text(truncated(text, msg::MAX_TEXT_LENGTH));
  r.requester(truncated(requester_, msg::MAX_REQUESTER_LENGTH));
  Reply reply;
  if (!request_writer_ || !request_writer_->write(r)) {
    reply.text = "could not send the request";
    return reply;
  }
  std::unique_lock lock(mutex_);
  if (!changed_.wait_for(lock, timeout, [&] { return reply_.has_value(); })) {
    pending_request_id_ = 0;
    reply.text = "no reply from the supervisor on " + where() + " within " +
                 std::to_string(std::chrono::duration_cast<std::chrono::seconds>(timeout).count()) +
                 " s";
    return reply;
  }
  pending_request_id_ = 0;
  reply.answered = true;
  reply.noted = reply_->kind() == msg::EVENT_NOTE;
  reply.accepted = reply.noted || reply_->kind() == msg::EVENT_OPERATOR_ACTION;
  reply.text = reply_->text().to_string();
  reply.plant_seq = reply_->plant_seq();
  return reply;
}

std::optional<msg::SupervisorState> SupervisorClient::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

std::string SupervisorClient::where() const {
  return "rig '" + participant_.rig() + "' (domain " + std::to_string(participant_.domain_id()) +
         ")";
}

}  // namespace maglev::supervisor
