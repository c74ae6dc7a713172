#include "dashboard/gateway/client_outbox.h"

#include <utility>

namespace maglev::dashboard {

void ClientOutbox::put_frame(std::vector<std::uint8_t> frame) {
  std::lock_guard lock(mutex_);
  if (frame_) ++frames_dropped_;
  frame_ = std::move(frame);
}

bool ClientOutbox::put_control(std::string text) {
  std::lock_guard lock(mutex_);
  if (overflowed_) return false;
  if (control_.size() >= max_control_) {
    overflowed_ = true;
    return false;
  }
  control_.push_back(std::move(text));
  return true;
}

ClientOutbox::Next ClientOutbox::take() {
  std::lock_guard lock(mutex_);
  Next next;
  if (!control_.empty()) {
    next.control = std::move(control_.front());
    control_.pop_front();
  } else if (frame_) {
    next.frame = std::move(*frame_);
    frame_.reset();
  }
  return next;
}

std::uint64_t ClientOutbox::frames_dropped() const {
  std::lock_guard lock(mutex_);
  return frames_dropped_;
}

bool ClientOutbox::overflowed() const {
  std::lock_guard lock(mutex_);
  return overflowed_;
}

}  // namespace maglev::dashboard
