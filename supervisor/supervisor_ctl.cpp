#include "supervisor/supervisor_ctl.h"

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include "supervisor/names.h"
#include "supervisor/wire_bounds.h"
#include "transport/dds_reader.h"
#include "transport/dds_writer.h"
#include "transport/wire_types.h"

namespace maglev::supervisor {
namespace {

using namespace std::chrono_literals;
using transport::QosRole;
namespace topics = transport::topics;

constexpr double kFindSupervisorS = 5.0;
constexpr double kFindSecuredSupervisorS = 20.0;
constexpr auto kReplyTimeout = 5s;

std::string where(const transport::Participant& p) {
  return "rig '" + p.rig() + "' (domain " + std::to_string(p.domain_id()) + ")";
}

/// How long the command looks for the supervisor: an authenticated participant must first
/// finish a handshake with every participant on the rig, which on a loaded machine has taken
/// longer than the 5 s that are plenty without DDS Security.
std::chrono::steady_clock::duration find_timeout(const transport::Participant& p,
                                                 const CtlCommand& c) {
  const double s = c.find_timeout_s > 0.0 ? c.find_timeout_s
                   : p.security_enabled() ? kFindSecuredSupervisorS
                                          : kFindSupervisorS;
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

std::string not_found(const transport::Participant& p, const CtlCommand& c) {
  const double s = std::chrono::duration<double>(find_timeout(p, c)).count();
  std::ostringstream text;
  text << "no supervisor found on " << where(p) << " within " << s << " s";
  if (c.find_timeout_s <= 0.0) text << " (--find-timeout waits longer)";
  return text.str();
}

std::uint64_t unique_request_id() {
  std::random_device random;
  std::uint64_t id = (static_cast<std::uint64_t>(random()) << 32) ^ random();
  id ^= static_cast<std::uint64_t>(::getpid()) << 16;
  return id == 0 ? 1 : id;
}

/// The latest SupervisorState, waited for by the status and wait commands.
class StateWatch {
 public:
  explicit StateWatch(transport::Participant& p)
      : reader_(p, topics::kSupervisorState, QosRole::kLatched,
                [this](const msg::SupervisorState& s, const auto&) {
                  std::lock_guard lock(mutex_);
                  state_ = s;
                  changed_.notify_all();
                }) {}

  /// Waits until `done(state)` or the deadline; returns the last state seen, if any.
  template <class Predicate>
  std::optional<msg::SupervisorState> wait(std::chrono::steady_clock::time_point deadline,
                                           Predicate done) {
    std::unique_lock lock(mutex_);
    changed_.wait_until(lock, deadline, [&] { return state_ && done(*state_); });
    return state_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<msg::SupervisorState> state_;
  transport::Reader<msg::SupervisorStatePubSubType> reader_;
};

void print_state(const msg::SupervisorState& s) {
  std::cout << "state: " << state_name(s.state()) << "\n"
            << "active controller: "
            << (s.active_controller_id().size() ? s.active_controller_id().to_string() : "(none)")
            << "\n"
            << "last plant seq: " << s.last_plant_seq() << "\n"
            << "recording: "
            << (s.recording_path().size() ? s.recording_path().to_string() : "(off)") << "\n";
  if (s.recording_error().size()) {
    std::cout << "recording FAILED: " << s.recording_error().to_string()
              << " (latched until reset)\n";
  }
  std::cout << "latched trips:";
  if (s.latched_trips().empty()) std::cout << " none";
  std::cout << "\n";
  for (const auto& t : s.latched_trips()) {
    std::cout << "  " << trip_cause_name(t.cause()) << " (" << t.subject().to_string()
              << ") at seq " << t.plant_seq() << ": " << t.detail().to_string() << "\n";
  }
}

int status(transport::Participant& p, const CtlCommand& c) {
  StateWatch watch(p);
  const auto state = watch.wait(std::chrono::steady_clock::now() + find_timeout(p, c),
                                [](const auto&) { return true; });
  if (!state) {
    std::cerr << not_found(p, c) << "\n";
    return 1;
  }
  print_state(*state);
  return 0;
}

int wait_for(transport::Participant& p, const CtlCommand& c) {
  const auto target = state_from_name(c.argument);
  if (!target) {
    std::cerr << "unknown state '" << c.argument
              << "' (IDLE, ARMED, LEVITATING, TRIPPED, LANDING, ESTOP)\n";
    return 1;
  }
  StateWatch watch(p);
  const auto start = std::chrono::steady_clock::now();
  const auto first = watch.wait(start + find_timeout(p, c), [](const auto&) { return true; });
  if (!first) {
    std::cerr << not_found(p, c) << "\n";
    return 1;
  }
  const auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(c.timeout_s));
  const auto last =
      watch.wait(deadline, [&](const msg::SupervisorState& s) { return s.state() == *target; });
  if (last && last->state() == *target) {
    std::cout << "state " << state_name(*target) << "\n";
    return 0;
  }
  std::cerr << "timed out after " << c.timeout_s << " s waiting for " << state_name(*target)
            << " (state is " << (last ? state_name(last->state()) : std::string("unknown"))
            << ")\n";
  return 1;
}

std::optional<std::uint32_t> action_of(const std::string& command) {
  return request_from_name(command);
}

int send_request(transport::Participant& p, std::uint32_t action, const CtlCommand& c) {
  const auto request_id = unique_request_id();
  std::mutex mutex;
  std::condition_variable replied;
  std::optional<msg::SupervisorEvent> reply;
  transport::Reader<msg::SupervisorEventPubSubType> events(
      p, topics::kSupervisorEvent, QosRole::kEvent,
      [&](const msg::SupervisorEvent& e, const auto&) {
        if (e.request_id() != request_id) return;
        if (e.kind() != msg::EVENT_OPERATOR_ACTION && e.kind() != msg::EVENT_REQUEST_REJECTED &&
            e.kind() != msg::EVENT_NOTE)
          return;
        std::lock_guard lock(mutex);
        reply = e;
        replied.notify_all();
      });
  transport::Writer<msg::SupervisorRequestPubSubType> requests(p, topics::kSupervisorRequest,
                                                               QosRole::kRequest);
  const auto start = std::chrono::steady_clock::now();
  const auto left = [&] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
        find_timeout(p, c) - (std::chrono::steady_clock::now() - start));
  };
  // The supervisor is the process that writes supervisor/event; the request must wait for its
  // reader, not for just any: a maglev-recorder reads supervisor/request too, and a request
  // written when only the recorder matched never reaches the supervisor (the topic is volatile).
  const auto supervisor_found = [&] {
    if (!events.wait_for_writers(1, left())) return false;
    for (;;) {
      for (const auto& participant : events.matched_writer_participants()) {
        if (requests.wait_for_reader_of(participant, std::chrono::milliseconds(0))) return true;
      }
      if (left().count() <= 0) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  };
  if (!supervisor_found()) {
    std::cerr << not_found(p, c) << "\n";
    return 1;
  }
  msg::SupervisorRequest r;
  r.request_id(request_id);
  r.action(action);
  r.value(c.value);
  r.argument(truncated(c.argument, msg::MAX_ID_LENGTH));
  r.text(truncated(c.text, msg::MAX_TEXT_LENGTH));
  char host[64] = {};
  ::gethostname(host, sizeof host - 1);
  r.requester(truncated("ctl@" + std::string(host), msg::MAX_REQUESTER_LENGTH));
  if (!requests.write(r)) {
    std::cerr << "could not send the request\n";
    return 1;
  }
  std::unique_lock lock(mutex);
  if (!replied.wait_for(lock, kReplyTimeout, [&] { return reply.has_value(); })) {
    std::cerr << "no reply from the supervisor on " << where(p) << " within 5 s\n";
    return 1;
  }
  const bool noted = reply->kind() == msg::EVENT_NOTE;
  const bool accepted = noted || reply->kind() == msg::EVENT_OPERATOR_ACTION;
  std::cout << (noted      ? "noted: "
                : accepted ? "accepted: "
                           : "rejected: ")
            << reply->text().to_string() << "\n";
  return accepted ? 0 : 1;
}

}  // namespace

int run_ctl(const CtlCommand& c) {
  auto config = c.participant;
  config.name = "supervisor-ctl";
  transport::Participant p(config);
  if (c.command == "status") return status(p, c);
  if (c.command == "wait") return wait_for(p, c);
  const auto action = action_of(c.command);
  if (!action) {
    std::cerr << "unknown ctl command '" << c.command << "'\n";
    return 1;
  }
  return send_request(p, *action, c);
}

}  // namespace maglev::supervisor
