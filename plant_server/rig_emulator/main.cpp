// maglev-rig-emulator: an I/O board of plant_server/RIG_PROTOCOL.md on UDP, backed by the
// simulator of any configured rig, with seeded fault injection on its replies. Wiring only:
// the board's behaviour is RigDevice.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <random>
#include <thread>

#include "config/config_error.h"
#include "config/rig_config.h"
#include "plant_server/rig_emulator/rig_device.h"
#include "transport/loop_clock.h"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

/// Faults injected on the replies to COMMAND frames (SYNC replies are left alone so that the
/// host's handshake, and with it the accounting, is deterministic). One draw per reply picks
/// at most one fault, so every injected fault maps to exactly one host counter.
struct FaultCounters {
  std::uint64_t replies = 0, dropped = 0, corrupted = 0, duplicated = 0, delayed = 0;
};

}  // namespace

int main(int argc, char** argv) {
  using namespace maglev;
  CLI::App app{"maglev-rig-emulator: a simulated rig behind the UDP rig I/O protocol"};
  std::string rig_path;
  std::string bind_address = "127.0.0.1";
  int port = 47000;
  double drop_rate = 0.0, corrupt_rate = 0.0, duplicate_rate = 0.0;
  double delay_us = 0.0;
  double watchdog_ms = 20.0;
  std::uint64_t seed = 1;
  app.add_option("--rig", rig_path, "rig YAML file")->required()->check(CLI::ExistingFile);
  app.add_option("--port", port, "UDP port to serve (0: any free one, printed at start)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--bind", bind_address, "IPv4 address to bind");
  app.add_option("--drop-rate", drop_rate, "probability that a reply is not sent")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--corrupt-rate", corrupt_rate, "probability that a reply has one bit flipped")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--duplicate-rate", duplicate_rate, "probability that a reply is sent twice")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--delay-us", delay_us, "delay of every reply [us]")->check(CLI::Range(0.0, 1e7));
  app.add_option("--watchdog-ms", watchdog_ms,
                 "de-energise when no valid command came for this long [ms]")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of the fault injection");
  CLI11_PARSE(app, argc, argv);
  if (drop_rate + corrupt_rate + duplicate_rate > 1.0) {
    std::fprintf(stderr, "maglev-rig-emulator: the fault rates add up to more than 1\n");
    return 2;
  }

  try {
    const config::RigConfig rig = config::load_rig(rig_path);
    plant_server::RigDevice device(config::make_plant(rig), rig.sample_period_s,
                                   static_cast<std::int64_t>(watchdog_ms * 1e6));

    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    if (fd < 0 || inet_pton(AF_INET, bind_address.c_str(), &addr.sin_addr) != 1 ||
        ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      std::perror(("maglev-rig-emulator: bind " + bind_address).c_str());
      return 1;
    }
    socklen_t addr_len = sizeof addr;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &addr_len);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::printf(
        "maglev-rig-emulator: rig '%s' (%s, %d channels, Ts = %g us) listening on %s:%u; faults: "
        "drop %g, corrupt %g, duplicate %g, delay %g us, seed %llu; watchdog %g ms\n",
        rig.name.c_str(), rig.model.c_str(), device.plant().channel_count(),
        rig.sample_period_s * 1e6, bind_address.c_str(), ntohs(addr.sin_port), drop_rate,
        corrupt_rate, duplicate_rate, delay_us, static_cast<unsigned long long>(seed), watchdog_ms);
    std::fflush(stdout);

    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    FaultCounters faults;
    std::array<std::uint8_t, plant_server::rig_frames::kMaxFrameBytes + 1> in{};
    std::array<std::uint8_t, plant_server::rig_frames::kMaxFrameBytes> out{};
    for (;;) {
      const bool stopping = g_stop.load();
      pollfd p{fd, POLLIN, 0};
      // Wake at least every millisecond for the watchdog and for Ctrl-C.
      if (!stopping && ::poll(&p, 1, 1) <= 0) {
        device.poll(transport::monotonic_ns());
        continue;
      }
      sockaddr_in from{};
      socklen_t from_len = sizeof from;
      // Once stopping, answer what is already queued and leave: whatever a host sent before
      // the signal is accounted for in the report.
      const ssize_t n =
          ::recvfrom(fd, in.data(), in.size(), MSG_TRUNC | (stopping ? MSG_DONTWAIT : 0),
                     reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n < 0 && stopping && errno != EINTR) break;
      if (n < 0) continue;
      // A datagram longer than any frame is passed on at its true length, so it is rejected.
      const std::size_t length = std::min(static_cast<std::size_t>(n), in.size());
      const std::uint64_t syncs_before = device.counters().syncs;
      std::size_t reply_bytes = device.handle(std::span<const std::uint8_t>(in.data(), length),
                                              transport::monotonic_ns(), out);
      if (reply_bytes == 0) continue;
      const bool is_sync_reply = device.counters().syncs != syncs_before;
      int copies = 1;
      if (!is_sync_reply) {
        ++faults.replies;
        const double r = uniform(rng);
        if (r < drop_rate) {
          ++faults.dropped;
          copies = 0;
        } else if (r < drop_rate + corrupt_rate) {
          ++faults.corrupted;
          const std::uint64_t bit = rng() % (reply_bytes * 8);
          out[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
        } else if (r < drop_rate + corrupt_rate + duplicate_rate) {
          ++faults.duplicated;
          copies = 2;
        }
        if (delay_us > 0.0 && copies > 0) {
          ++faults.delayed;
          std::this_thread::sleep_for(std::chrono::nanoseconds(std::llround(delay_us * 1e3)));
        }
      }
      for (int i = 0; i < copies; ++i) {
        ::sendto(fd, out.data(), reply_bytes, 0, reinterpret_cast<const sockaddr*>(&from),
                 from_len);
      }
    }
    ::close(fd);
    const auto& c = device.counters();
    std::printf(
        "maglev-rig-emulator: stopped; device applied=%llu syncs=%llu stale=%llu "
        "missed_ticks=%llu crc_errors=%llu malformed=%llu estops=%llu watchdog_trips=%llu; "
        "injected replies=%llu dropped=%llu corrupted=%llu duplicated=%llu delayed=%llu\n",
        static_cast<unsigned long long>(c.commands_applied),
        static_cast<unsigned long long>(c.syncs), static_cast<unsigned long long>(c.stale),
        static_cast<unsigned long long>(c.missed_ticks),
        static_cast<unsigned long long>(c.crc_errors), static_cast<unsigned long long>(c.malformed),
        static_cast<unsigned long long>(c.estops),
        static_cast<unsigned long long>(c.watchdog_trips),
        static_cast<unsigned long long>(faults.replies),
        static_cast<unsigned long long>(faults.dropped),
        static_cast<unsigned long long>(faults.corrupted),
        static_cast<unsigned long long>(faults.duplicated),
        static_cast<unsigned long long>(faults.delayed));
    std::fflush(stdout);
    return 0;
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "maglev-rig-emulator: %s\n", e.what());
    return 1;
  }
}
