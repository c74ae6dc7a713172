// A rig behind an embedded I/O board on UDP (plant_server/RIG_PROTOCOL.md): the RigBackend
// that sends each tick's drive as a COMMAND frame and takes the next tick's measurement
// from the board's SAMPLE frame.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "plant_server/rig_backend.h"
#include "plant_server/rig_frames.h"

namespace maglev::plant_server {

struct UdpRigOptions {
  std::string host = "127.0.0.1";  // the board's address (numeric IPv4 or a host name)
  std::uint16_t port = 47000;      // the board's UDP port
  int channel_count = 1;           // must match the board's, or every frame is rejected
  // Longest wait for a tick's SAMPLE inside read() [ns]. The board was asked for it one
  // tick earlier, so in realtime mode it is normally already there; a sample not in by then
  // is lost for its tick.
  std::int64_t io_timeout_ns = 200'000;
  double connect_timeout_s = 2.0;  // start-up: how long to retry the SYNC handshake [s]
};

/// Frame accounting of one UdpRig, as RIG_PROTOCOL.md "Host accounting" defines it.
struct UdpRigCounters {
  std::uint64_t frames_sent = 0;       // COMMAND frames sent, SYNC ones included
  std::uint64_t samples_received = 0;  // valid samples accepted for their own tick
  std::uint64_t lost = 0;              // ticks whose sample was not accepted by the timeout
  std::uint64_t late = 0;              // valid samples that arrived after their tick gave up
  std::uint64_t duplicate = 0;         // valid samples of a seq already accepted or late
  std::uint64_t out_of_order = 0;      // valid samples of a tick not yet requested
  std::uint64_t crc_errors = 0;        // datagrams whose CRC-32C did not match
  std::uint64_t malformed = 0;         // any other rejected datagram (length, magic, ...)
  std::uint64_t send_errors = 0;       // COMMAND frames the socket refused
  std::uint64_t device_trips = 0;      // samples on which a latched device trip first appeared
};

/// The UDP rig backend. One non-blocking socket connected to the board, so the kernel drops
/// datagrams from anyone else. Per tick: read() waits at most io_timeout for SAMPLE{seq=k}
/// (requested by the previous tick's COMMAND), classifying everything else it drains
/// (duplicate, late, out of order, CRC error, malformed) and dropping it; write() keeps the
/// drive and finish_tick() sends COMMAND{seq=k} with it. A tick without a valid sample
/// returns false from read() with the last valid measurement in place, which PlantLoop
/// treats like a missed command, so a bad frame never reaches a coil as garbage. The
/// constructor performs the SYNC handshake (throws std::runtime_error if the board does not
/// answer), so tick 0 already has a measurement. Loop path: no allocation, no blocking
/// beyond the bounded wait, no locks.
class UdpRig final : public RigBackend {
 public:
  explicit UdpRig(const UdpRigOptions& options);
  /// Sends a final de-energising COMMAND, then closes the socket.
  ~UdpRig() override;
  UdpRig(const UdpRig&) = delete;
  UdpRig& operator=(const UdpRig&) = delete;

  std::string_view kind() const override { return "udp"; }
  int channel_count() const override { return options_.channel_count; }
  bool read(core::PlantSignals& signals) override;
  void write(std::span<const double> voltage_v) override;
  void finish_tick(double dt_s) override;

  /// Sends an ESTOP COMMAND at once (outside the tick order): the board de-energises and
  /// latches until it is sent a de-energised command again.
  void estop();

  /// Classifies every datagram already queued, without waiting (before the counters are
  /// reported at shutdown, so replies still in the socket are accounted for).
  void drain();

  const UdpRigCounters& counters() const { return counters_; }
  /// Status bits of the last accepted sample (rig_frames::status_bits).
  std::uint8_t device_status() const { return last_.status; }
  /// The tick whose sample the next read() expects.
  std::uint64_t next_seq() const { return seq_; }
  std::string counters_text() const;

 private:
  /// Drains the socket, waiting until `deadline_ns` (CLOCK_MONOTONIC) for SAMPLE{seq_};
  /// returns true once it has been accepted.
  bool receive_until(std::int64_t deadline_ns);
  /// Classifies and, if it is the awaited sample, accepts one datagram.
  bool take(std::span<const std::uint8_t> datagram);
  /// One non-blocking receive into take(); false when nothing was queued.
  bool receive_one();
  void send(std::uint8_t flags);
  bool was_accepted(std::uint64_t seq) const;

  UdpRigOptions options_;
  int fd_ = -1;
  std::uint64_t seq_ = 0;       // the tick in progress
  bool have_current_ = false;   // SAMPLE{seq_} accepted already
  rig_frames::Sample last_;     // last accepted sample
  rig_frames::Sample scratch_;  // decode target, so a rejected frame leaves last_ alone
  std::array<float, rig_frames::kMaxChannels> drive_v_{};
  // accepted_[s % N] == s + 1 iff sample s was accepted: tells a duplicate from a late one.
  static constexpr std::size_t kAcceptedWindow = 256;
  std::array<std::uint64_t, kAcceptedWindow> accepted_{};
  // refused_[s % N] == s + 1 iff sample s came late: its copies are duplicates, not late.
  std::array<std::uint64_t, kAcceptedWindow> refused_{};
  UdpRigCounters counters_;
};

/// Parses "HOST:PORT" for --device; throws std::invalid_argument on a malformed value.
void parse_device_address(const std::string& text, std::string& host, std::uint16_t& port);

}  // namespace maglev::plant_server
