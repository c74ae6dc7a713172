// The supervisor's side of a recorder process (`recorder: process`): what to tell it, and what
// its recorder/status means for the state machine.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "transport/wire_types.h"

namespace maglev::supervisor {

/// Follows one maglev-recorder process through its recorder/status and turns what it reports
/// into the state machine's recording inputs (started, stopped on request, failed), and makes
/// the recorder/control messages the supervisor publishes. It follows the first recorder it
/// hears (by origin) until that one is lost: no status for `lost_timeout_s` of wall time, which
/// counts as a failed recording once (a recorder that died or hangs records nothing). Before any
/// recorder was heard nothing is reported (the rig is simply not recorded yet). A recording path
/// that disappears without a stop request is a failure too. Pure logic: no DDS, no clock.
class RecorderLink {
 public:
  /// `first_control_seq`: seeded from the wall clock [ms] so a restarted supervisor's controls
  /// are newer than its predecessor's.
  RecorderLink(double lost_timeout_s, std::uint64_t first_control_seq);

  /// What the machine should hear of.
  struct Change {
    enum class Kind { kStarted, kStopped, kFailed } kind;
    std::string path;   ///< the file started, stopped or failed (may be empty on a failure)
    std::string error;  ///< kFailed
  };

  /// Record, joining a recording that runs already (the supervisor's start).
  msg::RecorderControl join();
  /// Record into a new file (a start-recording request).
  msg::RecorderControl start_new_file();
  /// Close the file and record nothing (a stop-recording request).
  msg::RecorderControl stop();

  std::vector<Change> on_status(const msg::RecorderStatus& status, std::int64_t now_wall_ns);
  std::vector<Change> on_timer(std::int64_t now_wall_ns);

  /// The followed recorder's current file, empty when none.
  const std::string& path() const { return path_; }
  /// The followed recorder's origin ("host:pid"), empty when none is followed.
  const std::string& origin() const { return origin_; }
  /// Statuses ignored because they came from a second recorder while the first one lives.
  std::uint64_t ignored_statuses() const { return ignored_; }

 private:
  msg::RecorderControl control(bool record, bool new_file);

  std::int64_t lost_timeout_ns_;
  std::uint64_t next_control_seq_;
  bool stop_requested_ = false;
  std::string origin_;  // empty: none followed
  std::int64_t last_status_ns_ = 0;
  std::uint64_t failures_seen_ = 0;
  std::string path_;
  std::uint64_t ignored_ = 0;
};

}  // namespace maglev::supervisor
