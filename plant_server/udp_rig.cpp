#include "plant_server/udp_rig.h"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "transport/loop_clock.h"

namespace maglev::plant_server {

namespace rf = rig_frames;

namespace {
// One handshake attempt waits this long before the SYNC is sent again.
constexpr std::int64_t kSyncRetry_ns = 200'000'000;
}  // namespace

void parse_device_address(const std::string& text, std::string& host, std::uint16_t& port) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw std::invalid_argument("--device: expected HOST:PORT, got '" + text + "'");
  const std::string port_text = text.substr(colon + 1);
  char* end = nullptr;
  const long value = std::strtol(port_text.c_str(), &end, 10);
  if (*end != '\0' || value < 1 || value > 65535)
    throw std::invalid_argument("--device: port must be 1..65535, got '" + port_text + "'");
  host = text.substr(0, colon);
  port = static_cast<std::uint16_t>(value);
}

UdpRig::UdpRig(const UdpRigOptions& options) : options_(options) {
  if (options_.channel_count < 1 || options_.channel_count > rf::kMaxChannels)
    throw std::invalid_argument("UdpRig: channel count must be 1.." +
                                std::to_string(rf::kMaxChannels));
  if (options_.io_timeout_ns <= 0) throw std::invalid_argument("UdpRig: io timeout must be > 0");
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const std::string port_text = std::to_string(options_.port);
  if (const int rc = getaddrinfo(options_.host.c_str(), port_text.c_str(), &hints, &found);
      rc != 0 || found == nullptr) {
    throw std::runtime_error("UdpRig: cannot resolve '" + options_.host + "': " + gai_strerror(rc));
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  // Connected: the kernel then delivers datagrams from the board's address only.
  const bool connected = fd_ >= 0 && ::connect(fd_, found->ai_addr, found->ai_addrlen) == 0;
  const int error = errno;
  freeaddrinfo(found);
  if (!connected) {
    if (fd_ >= 0) ::close(fd_);
    throw std::runtime_error(std::string("UdpRig: socket/connect failed: ") + std::strerror(error));
  }
  // SYNC handshake: the board answers with its present measurement as SAMPLE{seq=0} and
  // expects COMMAND{seq=0} next. Without it tick 0 would have no valid measurement.
  const std::int64_t give_up_ns =
      transport::monotonic_ns() + static_cast<std::int64_t>(options_.connect_timeout_s * 1e9);
  while (!have_current_) {
    send(rf::command_flags::kSync);
    const std::int64_t now_ns = transport::monotonic_ns();
    if (receive_until(std::min(now_ns + kSyncRetry_ns, give_up_ns))) break;
    if (transport::monotonic_ns() >= give_up_ns) {
      ::close(fd_);
      throw std::runtime_error("UdpRig: no answer from the rig I/O board at " + options_.host +
                               ":" + port_text + " within " +
                               std::to_string(options_.connect_timeout_s) + " s");
    }
  }
}

UdpRig::~UdpRig() {
  // A final de-energised drive, so the board does not hold the last voltage until its
  // watchdog notices that the host is gone.
  drive_v_.fill(0.0f);
  send(0);
  ::close(fd_);
}

bool UdpRig::was_accepted(std::uint64_t seq) const {
  return accepted_[seq % kAcceptedWindow] == seq + 1;
}

bool UdpRig::take(std::span<const std::uint8_t> datagram) {
  const rf::DecodeError e = rf::decode_sample(datagram, options_.channel_count, scratch_);
  if (e == rf::DecodeError::kBadCrc) {
    ++counters_.crc_errors;
    return false;
  }
  if (e != rf::DecodeError::kOk) {
    ++counters_.malformed;
    return false;
  }
  const std::uint64_t s = scratch_.seq;
  if (s > seq_) {
    ++counters_.out_of_order;  // a tick not asked for yet: the board is out of step
    return false;
  }
  if (was_accepted(s) || refused_[s % kAcceptedWindow] == s + 1) {
    ++counters_.duplicate;  // a second copy, of an accepted or of a late sample
    return false;
  }
  if (s < seq_) {
    ++counters_.late;  // its tick already went ahead without it
    refused_[s % kAcceptedWindow] = s + 1;
    return false;
  }
  constexpr std::uint8_t kLatched =
      rf::status_bits::kWatchdogTripped | rf::status_bits::kEstopLatched;
  if ((scratch_.status & kLatched) != 0 && (last_.status & kLatched) == 0) ++counters_.device_trips;
  last_ = scratch_;
  accepted_[s % kAcceptedWindow] = s + 1;
  ++counters_.samples_received;
  have_current_ = true;
  return true;
}

bool UdpRig::receive_one() {
  // One byte more than the longest frame: a longer datagram is reported with its true
  // length (MSG_TRUNC) and rejected, never parsed truncated.
  std::array<std::uint8_t, rf::kMaxFrameBytes + 1> buffer;
  for (;;) {
    const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), MSG_TRUNC | MSG_DONTWAIT);
    if (n >= 0) {
      if (static_cast<std::size_t>(n) > buffer.size()) {
        ++counters_.malformed;
      } else {
        take(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)));
      }
      return true;
    }
    if (errno != EINTR) return false;
    // EAGAIN: nothing queued. ECONNREFUSED (the board's port is closed) is reported on a
    // connected socket once per ICMP message; either way there is no datagram to take.
  }
}

bool UdpRig::receive_until(std::int64_t deadline_ns) {
  while (!have_current_) {
    if (receive_one()) {
      // A flood of bad datagrams must not hold the tick beyond its deadline either.
      if (!have_current_ && transport::monotonic_ns() >= deadline_ns) return false;
      continue;
    }
    const std::int64_t left_ns = deadline_ns - transport::monotonic_ns();
    if (left_ns <= 0) return false;
    pollfd p{fd_, POLLIN, 0};
    const timespec ts{static_cast<time_t>(left_ns / 1'000'000'000),
                      static_cast<long>(left_ns % 1'000'000'000)};
    ::ppoll(&p, 1, &ts, nullptr);
  }
  return true;
}

void UdpRig::drain() {
  while (receive_one()) {
  }
}

bool UdpRig::read(core::PlantSignals& signals) {
  const bool valid = receive_until(transport::monotonic_ns() + options_.io_timeout_ns);
  if (!valid) ++counters_.lost;
  // Valid or not, the last accepted measurement: a hold, never a half-decoded frame.
  for (int c = 0; c < options_.channel_count; ++c) {
    signals.gap_m[c] = last_.gap_m[c];
    signals.coil_current_a[c] = last_.current_a[c];
  }
  signals.channel_count = options_.channel_count;
  return valid;
}

void UdpRig::write(std::span<const double> voltage_v) {
  for (int c = 0; c < options_.channel_count; ++c) {
    const double v = static_cast<std::size_t>(c) < voltage_v.size() ? voltage_v[c] : 0.0;
    drive_v_[c] = std::isfinite(v) ? static_cast<float>(v) : 0.0f;
  }
}

void UdpRig::finish_tick(double /*dt_s: the board's own clock times the tick*/) {
  bool any = false;
  for (int c = 0; c < options_.channel_count; ++c) any = any || drive_v_[c] != 0.0f;
  // 0 V everywhere is sent as "de-energised": that is what OFF/ESTOP/landed write, and it is
  // the command that clears a latched trip on the board.
  send(any ? rf::command_flags::kEnergise : std::uint8_t{0});
  ++seq_;
  have_current_ = false;
}

void UdpRig::estop() {
  drive_v_.fill(0.0f);
  send(rf::command_flags::kEstop);
}

void UdpRig::send(std::uint8_t flags) {
  rf::Command command;
  command.seq = seq_;
  command.host_time_ns = transport::monotonic_ns();
  command.flags = flags;
  command.channel_count = options_.channel_count;
  command.voltage_v = drive_v_;
  std::array<std::uint8_t, rf::command_bytes(rf::kMaxChannels)> frame;
  const std::size_t bytes = rf::encode_command(command, frame);
  ++counters_.frames_sent;
  if (::send(fd_, frame.data(), bytes, MSG_DONTWAIT) != static_cast<ssize_t>(bytes))
    ++counters_.send_errors;
}

std::string UdpRig::counters_text() const {
  const UdpRigCounters& c = counters_;
  return "frames_sent=" + std::to_string(c.frames_sent) +
         " samples_received=" + std::to_string(c.samples_received) +
         " lost=" + std::to_string(c.lost) + " late=" + std::to_string(c.late) +
         " duplicate=" + std::to_string(c.duplicate) +
         " out_of_order=" + std::to_string(c.out_of_order) +
         " crc_errors=" + std::to_string(c.crc_errors) +
         " malformed=" + std::to_string(c.malformed) +
         " send_errors=" + std::to_string(c.send_errors) +
         " device_trips=" + std::to_string(c.device_trips);
}

}  // namespace maglev::plant_server
