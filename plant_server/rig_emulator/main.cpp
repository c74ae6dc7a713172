// maglev-rig-emulator: an I/O board of plant_server/RIG_PROTOCOL.md on UDP, backed by the
// simulator of any configured rig, with seeded fault injection on its replies. Wiring only:
// the board's behaviour is RigDevice, the faults are ReplyFaults.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <thread>

#include "config/config_error.h"
#include "config/rig_config.h"
#include "plant_server/rig_emulator/reply_faults.h"
#include "plant_server/rig_emulator/rig_device.h"
#include "transport/loop_clock.h"

namespace {

using maglev::plant_server::ReplyFaults;
using maglev::plant_server::RigDevice;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

struct Arguments {
  std::string rig_path;
  std::string bind_address = "127.0.0.1";
  int port = 47000;
  double watchdog_ms = 20.0;
  maglev::plant_server::ReplyFaultRates faults;
};

void add_options(CLI::App& app, Arguments& a) {
  app.add_option("--rig", a.rig_path, "rig YAML file")->required()->check(CLI::ExistingFile);
  app.add_option("--port", a.port, "UDP port to serve (0: any free one, printed at start)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--bind", a.bind_address, "IPv4 address to bind");
  app.add_option("--drop-rate", a.faults.drop, "probability that a reply is not sent")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--corrupt-rate", a.faults.corrupt, "probability that a reply has one bit flipped")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--duplicate-rate", a.faults.duplicate, "probability that a reply is sent twice")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--delay-us", a.faults.delay_us, "delay of every reply [us]")
      ->check(CLI::Range(0.0, 1e7));
  app.add_option("--watchdog-ms", a.watchdog_ms,
                 "de-energise when no valid command came for this long [ms]")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", a.faults.seed, "seed of the fault injection");
}

/// A UDP socket bound to address:port (0: any free port); the bound port in `port`. -1 on error.
int bind_socket(const std::string& address, int& port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (fd < 0 || inet_pton(AF_INET, address.c_str(), &addr.sin_addr) != 1 ||
      ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    std::perror(("maglev-rig-emulator: bind " + address).c_str());
    if (fd >= 0) ::close(fd);
    return -1;
  }
  socklen_t addr_len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &addr_len);
  port = ntohs(addr.sin_port);
  return fd;
}

/// Answers frames until Ctrl-C; then answers what is already queued and returns.
void serve(int fd, RigDevice& device, ReplyFaults& faults) {
  std::array<std::uint8_t, maglev::plant_server::rig_frames::kMaxFrameBytes + 1> in{};
  std::array<std::uint8_t, maglev::plant_server::rig_frames::kMaxFrameBytes> out{};
  for (;;) {
    const bool stopping = g_stop.load();
    pollfd p{fd, POLLIN, 0};
    // Wake at least every millisecond for the watchdog and for Ctrl-C.
    if (!stopping && ::poll(&p, 1, 1) <= 0) {
      device.poll(maglev::transport::monotonic_ns());
      continue;
    }
    sockaddr_in from{};
    socklen_t from_len = sizeof from;
    // Once stopping, answer what is already queued and leave: whatever a host sent before the
    // signal is accounted for in the report.
    const ssize_t n =
        ::recvfrom(fd, in.data(), in.size(), MSG_TRUNC | (stopping ? MSG_DONTWAIT : 0),
                   reinterpret_cast<sockaddr*>(&from), &from_len);
    if (n < 0 && stopping && errno != EINTR) break;
    if (n < 0) continue;
    // A datagram longer than any frame is passed on at its true length, so it is rejected.
    const std::size_t length = std::min(static_cast<std::size_t>(n), in.size());
    const std::uint64_t syncs_before = device.counters().syncs;
    const std::size_t reply_bytes = device.handle(std::span<const std::uint8_t>(in.data(), length),
                                                  maglev::transport::monotonic_ns(), out);
    if (reply_bytes == 0) continue;
    const bool is_sync_reply = device.counters().syncs != syncs_before;
    const int copies =
        is_sync_reply ? 1 : faults.apply(std::span<std::uint8_t>(out.data(), reply_bytes));
    if (!is_sync_reply && copies > 0 && faults.delay_ns() > 0) {
      std::this_thread::sleep_for(std::chrono::nanoseconds(faults.delay_ns()));
    }
    for (int i = 0; i < copies; ++i) {
      ::sendto(fd, out.data(), reply_bytes, 0, reinterpret_cast<const sockaddr*>(&from), from_len);
    }
  }
}

void print_report(const RigDevice& device, const ReplyFaults& faults) {
  const auto& c = device.counters();
  const auto& f = faults.counters();
  using ull = unsigned long long;
  std::printf(
      "maglev-rig-emulator: stopped; device applied=%llu syncs=%llu stale=%llu "
      "missed_ticks=%llu crc_errors=%llu malformed=%llu estops=%llu watchdog_trips=%llu; "
      "injected replies=%llu dropped=%llu corrupted=%llu duplicated=%llu delayed=%llu\n",
      ull(c.commands_applied), ull(c.syncs), ull(c.stale), ull(c.missed_ticks), ull(c.crc_errors),
      ull(c.malformed), ull(c.estops), ull(c.watchdog_trips), ull(f.replies), ull(f.dropped),
      ull(f.corrupted), ull(f.duplicated), ull(f.delayed));
  std::fflush(stdout);
}

int run(Arguments a) {
  using namespace maglev;
  const config::RigConfig rig = config::load_rig(a.rig_path);
  RigDevice device(config::make_plant(rig), rig.sample_period_s,
                   static_cast<std::int64_t>(a.watchdog_ms * 1e6));
  ReplyFaults faults(a.faults);
  const int fd = bind_socket(a.bind_address, a.port);
  if (fd < 0) return 1;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::printf(
      "maglev-rig-emulator: rig '%s' (%s, %d channels, Ts = %g us) listening on %s:%d; faults: "
      "drop %g, corrupt %g, duplicate %g, delay %g us, seed %llu; watchdog %g ms\n",
      rig.name.c_str(), rig.model.c_str(), device.plant().channel_count(),
      rig.sample_period_s * 1e6, a.bind_address.c_str(), a.port, a.faults.drop, a.faults.corrupt,
      a.faults.duplicate, a.faults.delay_us, static_cast<unsigned long long>(a.faults.seed),
      a.watchdog_ms);
  std::fflush(stdout);
  serve(fd, device, faults);
  ::close(fd);
  print_report(device, faults);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"maglev-rig-emulator: a simulated rig behind the UDP rig I/O protocol"};
  Arguments arguments;
  add_options(app, arguments);
  CLI11_PARSE(app, argc, argv);
  if (arguments.faults.drop + arguments.faults.corrupt + arguments.faults.duplicate > 1.0) {
    std::fprintf(stderr, "maglev-rig-emulator: the fault rates add up to more than 1\n");
    return 2;
  }
  try {
    return run(arguments);
  } catch (const maglev::config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "maglev-rig-emulator: %s\n", e.what());
    return 1;
  }
}
