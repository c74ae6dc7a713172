// A program's handle on a rig's supervisor over DDS: send requests and wait for their answers,
// follow the supervisor's state. What `supervisor ctl` and `maglev-experiment` both talk through.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "transport/dds_reader.h"
#include "transport/dds_writer.h"
#include "transport/participant.h"
#include "transport/wire_types.h"

namespace maglev::supervisor {

/// One participant's link to the supervisor of its rig. It keeps a reader of supervisor/state
/// (latched: the latest state arrives at once) and of supervisor/event, and a writer of
/// supervisor/request, for its whole life, so a program that sends many requests discovers the
/// supervisor once. A request is answered by the SupervisorEvent carrying its request_id
/// (accepted, rejected, or noted). Thread-safe; the readers' callbacks run on DDS threads.
class SupervisorClient {
 public:
  using Clock = std::chrono::steady_clock;

  /// `requester` is recorded with every request (e.g. "ctl@host", "experiment@host").
  SupervisorClient(transport::Participant& participant, std::string requester);

  /// Waits until the supervisor itself (the writer of supervisor/event, not just any reader of
  /// supervisor/request, such as a maglev-recorder) reads this client's requests; false when
  /// it did not within `timeout`.
  bool find(Clock::duration timeout);

  struct Reply {
    bool answered = false;        ///< false: no answer within the timeout
    bool accepted = false;        ///< accepted or noted
    bool noted = false;           ///< a note's answer
    std::string text;             ///< the supervisor's words
    std::uint64_t plant_seq = 0;  ///< the supervisor's latest plant tick when it answered
  };
  /// Sends a request (msg::REQUEST_*) and waits up to `timeout` for its answer. The supervisor
  /// must have been found first (find()), or the request may reach nobody.
  Reply request(std::uint32_t action, const std::string& argument = {}, double value = 0.0,
                const std::string& text = {}, Clock::duration timeout = std::chrono::seconds(5));

  /// The latest supervisor state, if one has arrived.
  std::optional<transport::wire::SupervisorState> state() const;
  /// Waits until the latest state satisfies `done` or `deadline` passes; returns the latest
  /// state either way (nullopt if none ever came).
  template <class Predicate>
  std::optional<transport::wire::SupervisorState> wait_state(Clock::time_point deadline,
                                                             Predicate done) const {
    std::unique_lock lock(mutex_);
    changed_.wait_until(lock, deadline, [&] { return state_ && done(*state_); });
    return state_;
  }

  /// Where the client is: "rig 'ball' (domain 7)", for messages.
  std::string where() const;

 private:
  void on_state(const transport::wire::SupervisorState& s);
  void on_event(const transport::wire::SupervisorEvent& e);

  transport::Participant& participant_;
  std::string requester_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::optional<transport::wire::SupervisorState> state_;
  std::uint64_t pending_request_id_ = 0;
  std::optional<transport::wire::SupervisorEvent> reply_;
  transport::Reader<transport::wire::SupervisorStatePubSubType> state_reader_;
  transport::Reader<transport::wire::SupervisorEventPubSubType> event_reader_;
  // Made on the first find(): a viewer may read the state but not write requests, and under DDS
  // Security a writer its permissions do not grant cannot be created.
  std::unique_ptr<transport::Writer<transport::wire::SupervisorRequestPubSubType>> request_writer_;
};

}  // namespace maglev::supervisor
