// What a system call and a thread wake-up cost on this machine: the unit in which the 10 kHz
// loop's budget is spent (bench/README.md). On a paravirtualised guest these are several times
// dearer than on bare metal, and every DDS delivery costs a few of them.
//   wakeup_cost [--rounds N]
// Prints, as medians over N rounds: a trivial system call (getppid), a futex wake with nobody
// waiting, clock_gettime (vDSO, no system call), a wake-up round trip between two threads
// through futexes (one wake each way: what a DDS delivery and its answer need at least), the
// same between two processes over an AF_UNIX datagram socket, and a 100 us clock_nanosleep's
// lateness with the default timer slack and with plant_server's.
#include <linux/futex.h>
#include <netinet/in.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <thread>
#include <vector>

#include "transport/loop_clock.h"

namespace {

using maglev::transport::monotonic_ns;

long futex(std::atomic<std::uint32_t>* word, int op, std::uint32_t value) {
  return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(word), op, value, nullptr, nullptr, 0);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}
double p99(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() * 99 / 100];
}

template <class F>
double per_call_ns(F f, int calls = 2000) {
  const std::int64_t t0 = monotonic_ns();
  for (int i = 0; i < calls; ++i) f();
  return static_cast<double>(monotonic_ns() - t0) / calls;
}

// Two threads hand a token back and forth through one futex word each: every hand-over is a
// FUTEX_WAKE by one thread and a wake-up of the other from FUTEX_WAIT.
std::vector<double> thread_ping_pong(int rounds) {
  std::atomic<std::uint32_t> ping{0}, pong{0};
  std::thread other([&] {
    for (std::uint32_t i = 1; i <= static_cast<std::uint32_t>(rounds); ++i) {
      while (ping.load(std::memory_order_acquire) < i) futex(&ping, FUTEX_WAIT_PRIVATE, i - 1);
      pong.store(i, std::memory_order_release);
      futex(&pong, FUTEX_WAKE_PRIVATE, 1);
    }
  });
  std::vector<double> rtt;
  rtt.reserve(static_cast<std::size_t>(rounds));
  for (std::uint32_t i = 1; i <= static_cast<std::uint32_t>(rounds); ++i) {
    std::this_thread::sleep_for(std::chrono::microseconds(100));  // let the other side sleep
    const std::int64_t t0 = monotonic_ns();
    ping.store(i, std::memory_order_release);
    futex(&ping, FUTEX_WAKE_PRIVATE, 1);
    while (pong.load(std::memory_order_acquire) < i) futex(&pong, FUTEX_WAIT_PRIVATE, i - 1);
    rtt.push_back(static_cast<double>(monotonic_ns() - t0));
  }
  other.join();
  return rtt;
}

std::vector<double> udp_ping_pong(int rounds) {
  int fds[2];
  if (socketpair(AF_UNIX, SOCK_DGRAM, 0, fds) != 0) return {};
  const pid_t child = fork();
  if (child == 0) {
    char b[96];
    for (int i = 0; i < rounds; ++i) {
      if (recv(fds[1], b, sizeof b, 0) <= 0) _exit(1);
      send(fds[1], b, sizeof b, 0);
    }
    _exit(0);
  }
  std::vector<double> rtt;
  char b[96]{};
  for (int i = 0; i < rounds; ++i) {
    std::this_thread::sleep_for(std::chrono::microseconds(100));
    const std::int64_t t0 = monotonic_ns();
    send(fds[0], b, sizeof b, 0);
    if (recv(fds[0], b, sizeof b, 0) <= 0) break;
    rtt.push_back(static_cast<double>(monotonic_ns() - t0));
  }
  waitpid(child, nullptr, 0);
  return rtt;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cost of a system call and of a thread wake-up on this machine"};
  int rounds = 5000;
  app.add_option("--rounds", rounds, "wake-up round trips per figure")
      ->check(CLI::Range(100, 1000000));
  CLI11_PARSE(app, argc, argv);

  std::vector<double> getppid_ns, wake_ns, gettime_ns;
  std::atomic<std::uint32_t> nobody{0};
  for (int i = 0; i < 21; ++i) {
    getppid_ns.push_back(per_call_ns([] { syscall(SYS_getppid); }));
    wake_ns.push_back(per_call_ns([&] { futex(&nobody, FUTEX_WAKE_PRIVATE, 1); }));
    gettime_ns.push_back(per_call_ns([] { (void)monotonic_ns(); }));
  }
  // The default timer slack (50 us) lets the kernel defer a SCHED_OTHER sleeper's wake-up to
  // batch timers; plant_server sets it to 1 ns (transport::apply_realtime).
  auto sleep_lateness = [&] {
    std::vector<double> late;
    for (int i = 0; i < rounds; ++i) {
      const std::int64_t deadline = monotonic_ns() + 100'000;
      maglev::transport::sleep_until_ns(deadline);
      late.push_back(static_cast<double>(monotonic_ns() - deadline));
    }
    return late;
  };
  const std::vector<double> sleep_late_default = sleep_lateness();
  prctl(PR_SET_TIMERSLACK, 1, 0, 0, 0);
  const std::vector<double> sleep_late = sleep_lateness();
  const std::vector<double> threads = thread_ping_pong(rounds);
  const std::vector<double> processes = udp_ping_pong(rounds);

  std::printf("%-58s %10s %10s\n", "figure", "median", "p99");
  std::printf("%-58s %8.2f us\n", "system call (getppid)", median(getppid_ns) * 1e-3);
  std::printf("%-58s %8.2f us\n", "futex wake, nobody waiting", median(wake_ns) * 1e-3);
  std::printf("%-58s %8.3f us\n", "clock_gettime (vDSO, no system call)",
              median(gettime_ns) * 1e-3);
  std::printf("%-58s %8.1f us %8.1f us\n", "100 us clock_nanosleep: lateness, default timer slack",
              median(sleep_late_default) * 1e-3, p99(sleep_late_default) * 1e-3);
  std::printf("%-58s %8.1f us %8.1f us\n", "100 us clock_nanosleep: lateness, timer slack 1 ns",
              median(sleep_late) * 1e-3, p99(sleep_late) * 1e-3);
  std::printf("%-58s %8.1f us %8.1f us\n", "two threads, futex wake-up there and back",
              median(threads) * 1e-3, p99(threads) * 1e-3);
  std::printf("%-58s %8.1f us %8.1f us\n", "two processes, datagram there and back (AF_UNIX)",
              median(processes) * 1e-3, p99(processes) * 1e-3);
  return 0;
}
