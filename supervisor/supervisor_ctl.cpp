#include "supervisor/supervisor_ctl.h"

#include <unistd.h>

#include <chrono>
#include <iostream>
#include <optional>
#include <sstream>

#include "supervisor/names.h"
#include "supervisor/supervisor_client.h"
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

int status(transport::Participant& p, SupervisorClient& client, const CtlCommand& c) {
  const auto state = client.wait_state(std::chrono::steady_clock::now() + find_timeout(p, c),
                                       [](const auto&) { return true; });
  if (!state) {
    std::cerr << not_found(p, c) << "\n";
    return 1;
  }
  print_state(*state);
  return 0;
}

int wait_for(transport::Participant& p, SupervisorClient& client, const CtlCommand& c) {
  const auto target = state_from_name(c.argument);
  if (!target) {
    std::cerr << "unknown state '" << c.argument
              << "' (IDLE, ARMED, LEVITATING, TRIPPED, LANDING, ESTOP)\n";
    return 1;
  }
  const auto start = std::chrono::steady_clock::now();
  const auto first =
      client.wait_state(start + find_timeout(p, c), [](const auto&) { return true; });
  if (!first) {
    std::cerr << not_found(p, c) << "\n";
    return 1;
  }
  const auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(c.timeout_s));
  const auto last = client.wait_state(
      deadline, [&](const msg::SupervisorState& s) { return s.state() == *target; });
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

int send_request(transport::Participant& p, SupervisorClient& client, std::uint32_t action,
                 const CtlCommand& c) {
  if (!client.find(find_timeout(p, c))) {
    std::cerr << not_found(p, c) << "\n";
    return 1;
  }
  const auto reply = client.request(action, c.argument, c.value, c.text, kReplyTimeout);
  if (!reply.answered) {
    std::cerr << reply.text << "\n";
    return 1;
  }
  std::cout << (reply.noted      ? "noted: "
                : reply.accepted ? "accepted: "
                                 : "rejected: ")
            << reply.text << "\n";
  return reply.accepted ? 0 : 1;
}

}  // namespace

int run_ctl(const CtlCommand& c) {
  auto config = c.participant;
  config.name = "supervisor-ctl";
  transport::Participant p(config);
  char host[64] = {};
  ::gethostname(host, sizeof host - 1);
  SupervisorClient client(p, "ctl@" + std::string(host));
  if (c.command == "status") return status(p, client, c);
  if (c.command == "wait") return wait_for(p, client, c);
  const auto action = action_of(c.command);
  if (!action) {
    std::cerr << "unknown ctl command '" << c.command << "'\n";
    return 1;
  }
  return send_request(p, client, *action, c);
}

}  // namespace maglev::supervisor
