// `supervisor ctl`: the command-line client of a running supervisor.
#pragma once

#include <string>

#include "transport/participant.h"

namespace maglev::supervisor {

/// One ctl invocation. `command` is a request name (arm, levitate, land, estop, reset,
/// disarm, activate, step, start-recording, stop-recording) or "status" / "wait".
struct CtlCommand {
  std::string command;
  std::string argument;     ///< activate: controller id; wait: state name
  double value = 0.0;       ///< step: reference offset from the operating gap [m]
  std::string text;         ///< note: the text, tags appended as " #tag"
  double timeout_s = 30.0;  ///< wait: how long to wait for the state [s]
  /// How long to look for the rig's supervisor before giving up [s]; 0 picks 5 s, or 20 s under
  /// DDS Security, where every new participant first authenticates with each one on the rig.
  double find_timeout_s = 0.0;
  transport::ParticipantConfig participant;
};

/// Runs a ctl command against the supervisor of the rig and prints the outcome. A
/// request waits up to 5 s for the SupervisorEvent answering its request_id and prints
/// "accepted: ..." or "rejected: ..."; `status` prints the SupervisorState; `wait` waits
/// for the named state. Returns the process exit code: 0 on success/accepted, 1 on
/// rejection, timeout, or when no supervisor is found on the rig within `find_timeout_s`.
int run_ctl(const CtlCommand& command);

}  // namespace maglev::supervisor
