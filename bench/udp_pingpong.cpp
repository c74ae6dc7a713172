// Baseline for the DDS loop figures: a raw UDP loopback ping-pong at the plant's pacing.
// A "plant" thread sends a PlantSample-sized datagram on an absolute 10 kHz schedule; a
// forked "controller" process answers each with a VoltageCommand-sized datagram. A reply
// that is not back before the next tick is a deadline miss, exactly as in plant_server.
// With --responders 2 a second forked process answers every sample too (the shadow
// controller of every experiment): the first one's reply is the one that counts, the
// second's is received and dropped, as the plant keeps a shadow's answer.
// This is the floor any middleware adds to; bench/loop-bench.sh prints it next to the
// DDS loop measured in the same run.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "transport/latency_histogram.h"
#include "transport/loop_clock.h"

namespace {

constexpr std::size_t kSampleBytes = 288;  // sizeof(PlantSample)
constexpr std::size_t kCommandBytes = 96;  // sizeof(VoltageCommand)

int bound_socket(std::uint16_t port) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    std::perror("udp_pingpong: bind 127.0.0.1");
    _exit(2);
  }
  return fd;
}

sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return addr;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"raw UDP loopback ping-pong at the plant's 10 kHz pacing"};
  double seconds = 5.0;
  double period_s = 1e-4;
  std::uint16_t port = 47810;
  maglev::transport::RealtimeOptions rt;
  app.add_option("--seconds", seconds, "duration");
  app.add_option("--period", period_s, "tick period [s]");
  int responders = 1;
  app.add_option("--port", port, "first of the loopback UDP ports (one more per responder)");
  app.add_option("--responders", responders, "processes answering every sample (1: active only)")
      ->check(CLI::Range(1, 8));
  app.add_flag("--sched-fifo", rt.sched_fifo, "both ends under SCHED_FIFO");
  CLI11_PARSE(app, argc, argv);

  const std::string problem = maglev::transport::apply_realtime(rt);
  if (!problem.empty()) std::fprintf(stderr, "udp_pingpong: %s\n", problem.c_str());
  const auto plant_port = port;
  pid_t children[8]{};
  for (int r = 0; r < responders; ++r) {
    const auto controller_port = static_cast<std::uint16_t>(port + 1 + r);
    children[r] = fork();
    if (children[r] != 0) continue;
    const int fd = bound_socket(controller_port);
    const sockaddr_in to = loopback(plant_port);
    unsigned char in[kSampleBytes], out[kCommandBytes]{};
    out[8] = static_cast<unsigned char>(r);  // which responder answered
    for (;;) {
      const ssize_t n = recv(fd, in, sizeof in, 0);
      if (n <= 0) continue;
      if (n == 1) _exit(0);     // stop datagram
      std::memcpy(out, in, 8);  // echo the sequence number
      sendto(fd, out, sizeof out, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    }
  }
  const int fd = bound_socket(plant_port);
  sockaddr_in to[8];
  for (int r = 0; r < responders; ++r) to[r] = loopback(static_cast<std::uint16_t>(port + 1 + r));
  usleep(100000);
  maglev::transport::LatencyHistogram rtt;
  const auto period_ns = static_cast<std::int64_t>(period_s * 1e9);
  const auto ticks = static_cast<std::uint64_t>(seconds / period_s);
  std::uint64_t misses = 0;
  unsigned char sample[kSampleBytes]{}, reply[kCommandBytes];
  const std::int64_t start = maglev::transport::monotonic_ns() + 1'000'000;
  for (std::uint64_t k = 0; k < ticks; ++k) {
    const std::int64_t deadline = start + static_cast<std::int64_t>(k) * period_ns;
    maglev::transport::sleep_until_ns(deadline);
    std::memcpy(sample, &k, 8);
    const std::int64_t sent = maglev::transport::monotonic_ns();
    for (int r = 0; r < responders; ++r) {
      sendto(fd, sample, sizeof sample, 0, reinterpret_cast<const sockaddr*>(&to[r]), sizeof to[r]);
    }
    bool answered = false;
    for (;;) {
      const std::int64_t left_ns = deadline + period_ns - maglev::transport::monotonic_ns();
      if (left_ns <= 0) break;
      pollfd p{fd, POLLIN, 0};
      const timespec ts{0, static_cast<long>(left_ns)};
      if (ppoll(&p, 1, &ts, nullptr) <= 0) break;
      if (recv(fd, reply, sizeof reply, 0) == static_cast<ssize_t>(sizeof reply)) {
        std::uint64_t seq = 0;
        std::memcpy(&seq, reply, 8);
        if (seq == k && reply[8] == 0) {
          rtt.record(maglev::transport::monotonic_ns() - sent);
          answered = true;
          break;
        }
      }
    }
    if (!answered) ++misses;
  }
  const unsigned char stop = 0;
  for (int r = 0; r < responders; ++r) {
    sendto(fd, &stop, 1, 0, reinterpret_cast<const sockaddr*>(&to[r]), sizeof to[r]);
    waitpid(children[r], nullptr, 0);
  }
  std::printf(
      "udp loopback ping-pong (%s, %d responder%s): round trip p50 %.1f us, p99 %.1f us, max %.1f "
      "us; "
      "deadline misses %llu of %llu ticks\n",
      maglev::transport::running_sched_fifo() ? "SCHED_FIFO" : "SCHED_OTHER", responders,
      responders == 1 ? "" : "s", rtt.percentile_ns(0.5) * 1e-3, rtt.percentile_ns(0.99) * 1e-3,
      rtt.max_ns() * 1e-3, static_cast<unsigned long long>(misses),
      static_cast<unsigned long long>(ticks));
  return 0;
}
