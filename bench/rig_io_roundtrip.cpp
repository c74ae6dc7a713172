// Round trip of one rig I/O frame exchange (RIG_PROTOCOL.md) over loopback: UdpRig sends
// COMMAND{k} and waits for SAMPLE{k+1} from a RigDevice on another thread, which integrates
// the rig's simulated plant for one tick in between. Back to back, not paced: this is the
// cost the UDP backend adds to a tick, to set --io-timeout-us by and to compare with
// bench/udp_pingpong's raw-UDP floor.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <thread>

#include "config/rig_config.h"
#include "plant_server/rig_emulator/rig_device.h"
#include "plant_server/udp_rig.h"
#include "transport/latency_histogram.h"
#include "transport/loop_clock.h"

int main(int argc, char** argv) {
  using namespace maglev;
  CLI::App app{"round trip of one UDP rig I/O frame exchange over loopback"};
  std::string rig_path = std::string(MAGLEV_SOURCE_DIR) + "/config/rigs/ball.yaml";
  int ticks = 20000;
  app.add_option("--rig", rig_path, "rig YAML file");
  app.add_option("--ticks", ticks, "frame exchanges to time");
  CLI11_PARSE(app, argc, argv);

  const config::RigConfig rig = config::load_rig(rig_path);
  plant_server::RigDevice device(config::make_plant(rig), rig.sample_period_s, 1'000'000'000);
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    std::perror("rig_io_roundtrip: bind");
    return 1;
  }
  const timeval poll_period{0, 100'000};  // the server notices `stop` within 100 ms
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &poll_period, sizeof poll_period);
  std::atomic<bool> stop{false};
  std::thread board([&] {
    std::array<std::uint8_t, plant_server::rig_frames::kMaxFrameBytes + 1> in{};
    std::array<std::uint8_t, plant_server::rig_frames::kMaxFrameBytes> out{};
    while (!stop.load()) {
      sockaddr_in from{};
      socklen_t from_len = sizeof from;
      const ssize_t n =
          ::recvfrom(fd, in.data(), in.size(), 0, reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n <= 0) continue;
      const std::size_t reply =
          device.handle(std::span<const std::uint8_t>(in.data(), static_cast<std::size_t>(n)),
                        transport::monotonic_ns(), out);
      if (reply > 0)
        ::sendto(fd, out.data(), reply, 0, reinterpret_cast<const sockaddr*>(&from), from_len);
    }
  });

  transport::LatencyHistogram rtt;
  {
    plant_server::UdpRigOptions options;
    options.port = ntohs(addr.sin_port);
    options.channel_count = static_cast<int>(rig.channels.size());
    options.io_timeout_ns = 100'000'000;
    plant_server::UdpRig host(options);
    core::PlantSignals s;
    host.read(s);
    const double v = 0.0;
    for (int k = 0; k < ticks; ++k) {
      host.write(std::span<const double>(&v, 1));
      const std::int64_t sent_ns = transport::monotonic_ns();
      host.finish_tick(rig.sample_period_s);
      if (host.read(s)) rtt.record(transport::monotonic_ns() - sent_ns);
    }
    std::printf(
        "rig I/O frame exchange over loopback (COMMAND -> one simulated tick -> SAMPLE, %d "
        "exchanges): round trip p50 %.1f us, p99 %.1f us, max %.1f us; %s\n",
        ticks, rtt.percentile_ns(0.5) * 1e-3, rtt.percentile_ns(0.99) * 1e-3, rtt.max_ns() * 1e-3,
        host.counters_text().c_str());
  }
  stop.store(true);
  board.join();
  ::close(fd);
  return 0;
}
