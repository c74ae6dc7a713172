#include "supervisor/recorder_link.h"

#include <cstdio>
#include <utility>

namespace maglev::supervisor {

RecorderLink::RecorderLink(double lost_timeout_s, std::uint64_t first_control_seq)
    : lost_timeout_ns_(static_cast<std::int64_t>(lost_timeout_s * 1e9)),
      next_control_seq_(first_control_seq == 0 ? 1 : first_control_seq) {}

msg::RecorderControl RecorderLink::control(bool record, bool new_file) {
  msg::RecorderControl c;
  c.control_seq(next_control_seq_++);
  c.record(record);
  c.new_file(new_file);
  return c;
}

msg::RecorderControl RecorderLink::join() {
  stop_requested_ = false;
  return control(true, false);
}

msg::RecorderControl RecorderLink::start_new_file() {
  stop_requested_ = false;
  return control(true, true);
}

msg::RecorderControl RecorderLink::stop() {
  stop_requested_ = true;
  return control(false, false);
}

std::vector<RecorderLink::Change> RecorderLink::on_status(const msg::RecorderStatus& status,
                                                          std::int64_t now) {
  std::vector<Change> changes;
  const std::string origin = status.origin().to_string();
  if (origin_.empty()) {
    origin_ = origin;  // the first recorder heard, or the next one after a loss
    failures_seen_ = 0;
  } else if (origin != origin_) {
    ++ignored_;
    return changes;
  }
  last_status_ns_ = now;
  const std::string path = status.recording_path().to_string();
  if (status.failures() > failures_seen_) {
    failures_seen_ = status.failures();
    changes.push_back(
        {Change::Kind::kFailed, status.failed_path().to_string(), status.error().to_string()});
    if (path_ == status.failed_path().to_string()) path_.clear();
  }
  if (!path.empty() && path != path_) {
    path_ = path;
    changes.push_back({Change::Kind::kStarted, path, {}});
  } else if (path.empty() && !path_.empty()) {
    const std::string closed = std::exchange(path_, {});
    if (stop_requested_) {
      changes.push_back({Change::Kind::kStopped, closed, {}});
    } else {
      changes.push_back({Change::Kind::kFailed, closed, "the recorder closed it unasked"});
    }
  }
  return changes;
}

std::vector<RecorderLink::Change> RecorderLink::on_timer(std::int64_t now) {
  std::vector<Change> changes;
  if (origin_.empty() || now - last_status_ns_ < lost_timeout_ns_) return changes;
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.1f", static_cast<double>(lost_timeout_ns_) * 1e-9);
  changes.push_back({Change::Kind::kFailed, path_,
                     "recorder " + origin_ + " lost: no recorder/status for " + seconds + " s"});
  origin_.clear();
  path_.clear();
  return changes;
}

}  // namespace maglev::supervisor
