// What waits to be sent to one browser: plot frames may be dropped, state and events never.
#pragma once

#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace maglev::dashboard {

/// One WebSocket client's outgoing messages. Plot frames are newest-wins: a frame that has not
/// been taken when the next one comes is dropped and counted (a slow browser sees fewer frames,
/// never a growing delay, and the gateway and the loop never wait for it), and the count goes
/// out in the next frame's header. Messages on the control channel (state, events, request
/// acknowledgements) are kept in order and never dropped; a client that lets more than
/// `max_control` of them pile up is too far behind to be told the truth and is to be closed
/// (overflowed() says so). Producers (the DDS readers) and the client's writer take turns on a
/// mutex that each holds for a move: nothing here waits on the network.
class ClientOutbox {
 public:
  explicit ClientOutbox(std::size_t max_control = 4096) : max_control_(max_control) {}

  /// A new plot frame; the one still waiting, if any, is dropped.
  void put_frame(std::vector<std::uint8_t> frame);
  /// A control message (JSON text); false, and overflowed() from now on, past max_control.
  bool put_control(std::string text);

  /// What to send next: every control message first (the truth before the picture), then the
  /// newest frame. Empty when nothing waits.
  struct Next {
    std::optional<std::string> control;
    std::optional<std::vector<std::uint8_t>> frame;
  };
  Next take();

  std::uint64_t frames_dropped() const;
  bool overflowed() const;

 private:
  mutable std::mutex mutex_;
  std::size_t max_control_;
  std::deque<std::string> control_;
  std::optional<std::vector<std::uint8_t>> frame_;
  std::uint64_t frames_dropped_ = 0;
  bool overflowed_ = false;
};

}  // namespace maglev::dashboard
