// UdpRig against the real maglev-rig-emulator process over a real loopback socket: the
// host's counters match the faults the emulator injected exactly (RIG_PROTOCOL.md "Host
// accounting"), every accepted sample equals a local twin of the plant driven with the
// same voltages (so no fault ever desynchronises or corrupts the plant), and the board's
// watchdog, ESTOP latch and SYNC behave as the protocol requires.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <regex>
#include <thread>

#include "config/rig_config.h"
#include "plant_server/rig_frames.h"
#include "plant_server/udp_rig.h"
#include "tests/common/limit_malloc.h"
#include "tests/integration/process.h"

namespace maglev::plant_server {
namespace {

namespace rf = rig_frames;
using testing::Process;

const std::string kRig = std::string(MAGLEV_SOURCE_DIR) + "/config/rigs/ball.yaml";

/// One maglev-rig-emulator on an ephemeral loopback port, its log in a temp directory.
class Emulator {
 public:
  explicit Emulator(const std::vector<std::string>& extra) {
    char dir[] = "/tmp/maglev-udp-XXXXXX";
    if (mkdtemp(dir) == nullptr) throw std::runtime_error("mkdtemp");
    dir_ = dir;
    std::vector<std::string> argv{std::string(MAGLEV_BIN_DIR) + "/maglev-rig-emulator", "--rig",
                                  kRig, "--port", "0"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    process_ = std::make_unique<Process>("emulator", argv, dir_, dir_ + "/emulator.log");
    const std::regex listening("listening on 127\\.0\\.0\\.1:([0-9]+)");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      std::smatch m;
      const std::string log = process_->log();
      if (std::regex_search(log, m, listening)) {
        port_ = static_cast<std::uint16_t>(std::stoi(m[1]));
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    throw std::runtime_error("emulator did not start: " + process_->log());
  }
  ~Emulator() {
    process_.reset();  // SIGKILL if still running
    std::filesystem::remove_all(dir_);
  }
  std::uint16_t port() const { return port_; }
  /// SIGINT, wait for the exit, return the final report line's fields.
  std::string stop() {
    process_->signal(SIGINT);
    EXPECT_EQ(process_->wait(20), 0) << process_->log();
    return process_->log();
  }
  static std::uint64_t field(const std::string& log, const std::string& name) {
    std::smatch m;
    if (!std::regex_search(log, m, std::regex(" " + name + "=([0-9]+)")))
      throw std::runtime_error("no " + name + " in: " + log);
    return std::stoull(m[1]);
  }

 private:
  std::string dir_;
  std::unique_ptr<Process> process_;
  std::uint16_t port_ = 0;
};

UdpRigOptions options_for(const Emulator& e, std::int64_t timeout_ns = 500'000'000) {
  UdpRigOptions o;
  o.port = e.port();
  o.channel_count = 1;
  o.io_timeout_ns = timeout_ns;
  o.connect_timeout_s = 10.0;
  return o;
}

/// The plant the emulator runs, simulated here too: same rig file, same voltages.
struct Twin {
  config::RigConfig rig = config::load_rig(kRig);
  SimulatedRig sim{config::make_plant(rig)};
  core::PlantSignals read() {
    core::PlantSignals s;
    sim.read(s);
    return s;
  }
  void drive(double v) {
    sim.write(std::span<const double>(&v, 1));
    sim.finish_tick(rig.sample_period_s);
  }
};

// A drive that moves the current and the ball: a lift-off pulse, then a slow sine.
double profile_v(int k) { return 14.0 + 8.0 * std::sin(2.0 * M_PI * k / 700.0); }

/// Runs `ticks` ticks against the emulator and the twin; every accepted sample must be the
/// twin's, to the float32 of the wire; every rejected tick must hold the last accepted one.
void run_against_twin(UdpRig& rig, Twin& twin, int ticks, int& invalid_ticks,
                      const std::function<void(int)>& each_tick = {}) {
  core::PlantSignals s, held;
  for (int k = 0; k < ticks; ++k) {
    const bool valid = rig.read(s);
    const core::PlantSignals t = twin.read();
    if (valid) {
      ASSERT_EQ(static_cast<float>(s.gap_m[0]), static_cast<float>(t.gap_m[0])) << "tick " << k;
      ASSERT_EQ(static_cast<float>(s.coil_current_a[0]), static_cast<float>(t.coil_current_a[0]))
          << "tick " << k;
      held = s;
    } else {
      ++invalid_ticks;
      ASSERT_EQ(s.gap_m[0], held.gap_m[0]) << "an invalid tick must hold the last sample";
      ASSERT_EQ(s.coil_current_a[0], held.coil_current_a[0]);
    }
    if (each_tick) each_tick(k);
    const double v = profile_v(k);
    rig.write(std::span<const double>(&v, 1));
    rig.finish_tick(1e-4);
    twin.drive(static_cast<float>(v));  // the wire carries float32 volts
  }
}

TEST(UdpRig, CountersMatchTheInjectedFaultsExactly) {
  Emulator emulator({"--drop-rate", "0.03", "--corrupt-rate", "0.03", "--duplicate-rate", "0.03",
                     "--seed", "7", "--watchdog-ms", "10000"});
  Twin twin;
  constexpr int kTicks = 3000;
  int invalid = 0;
  std::string log;
  UdpRigCounters c;
  {
    // Every lost sample costs the timeout, so it is short; a sample that still comes after
    // it (a stalled emulator on a loaded machine) is "late" and the accounting says so.
    UdpRig rig(options_for(emulator, 30'000'000));
    run_against_twin(rig, twin, kTicks, invalid);
    core::PlantSignals s;
    if (!rig.read(s)) ++invalid;  // the sample the last command asked for
    log = emulator.stop();        // all of its replies are sent now
    rig.drain();
    c = rig.counters();
  }
  const std::uint64_t dropped = Emulator::field(log, "dropped");
  const std::uint64_t corrupted = Emulator::field(log, "corrupted");
  const std::uint64_t duplicated = Emulator::field(log, "duplicated");
  std::cout << "injected: dropped=" << dropped << " corrupted=" << corrupted
            << " duplicated=" << duplicated << "; host: lost=" << c.lost << " late=" << c.late
            << " crc_errors=" << c.crc_errors << " duplicate=" << c.duplicate
            << " samples_received=" << c.samples_received << "\n";
  EXPECT_EQ(Emulator::field(log, "replies"), static_cast<std::uint64_t>(kTicks));
  EXPECT_GT(dropped, 60u);  // the seed injects each fault ~120 times
  EXPECT_GT(corrupted, 60u);
  EXPECT_GT(duplicated, 60u);
  EXPECT_EQ(c.frames_sent, 1u + kTicks);  // SYNC + one COMMAND per tick
  EXPECT_EQ(c.lost, dropped + corrupted + c.late);
  EXPECT_EQ(static_cast<std::uint64_t>(invalid), c.lost);
  EXPECT_EQ(c.crc_errors, corrupted);
  EXPECT_EQ(c.duplicate, duplicated);
  EXPECT_EQ(c.samples_received, 1u + kTicks - dropped - corrupted - c.late);
  EXPECT_LE(c.late, 60u) << "a 30 ms stall every 50 ticks: the figures above mean little";
  EXPECT_EQ(c.out_of_order, 0u);
  EXPECT_EQ(c.malformed, 0u);
  EXPECT_EQ(c.device_trips, 0u);
  // The board applied every command once: lost replies never cost a plant tick.
  EXPECT_EQ(Emulator::field(log, "applied"), static_cast<std::uint64_t>(kTicks));
  EXPECT_EQ(Emulator::field(log, "missed_ticks"), 0u);
  EXPECT_EQ(Emulator::field(log, "stale"), 0u);
}

/// Sends one raw datagram to the emulator from another socket (a confused or hostile peer).
void send_raw(std::uint16_t port, const std::vector<std::uint8_t>& bytes) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(port);
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  ::close(fd);
}

TEST(UdpRig, GarbageCommandsNeverDriveTheEmulatedPlant) {
  Emulator emulator({"--watchdog-ms", "10000"});
  Twin twin;
  int invalid = 0;
  int bad_crc_sent = 0, malformed_sent = 0;
  {
    UdpRig rig(options_for(emulator));
    run_against_twin(rig, twin, 600, invalid, [&](int k) {
      if (k % 50 != 25) return;
      // A command for the very tick the board expects next, asking for 1000 V: applied, it
      // would throw the plant away from the twin at once.
      rf::Command c;
      c.seq = rig.next_seq();
      c.flags = rf::command_flags::kEnergise;
      c.channel_count = 1;
      c.voltage_v[0] = 1000.0f;
      std::vector<std::uint8_t> frame(rf::command_bytes(1));
      rf::encode_command(c, frame);
      auto flipped = frame;
      flipped[24] ^= 0x10;  // in the voltage
      send_raw(emulator.port(), flipped);
      ++bad_crc_sent;
      // Truncated by a byte: within the length bounds, so it is the CRC that rejects it.
      send_raw(emulator.port(), std::vector<std::uint8_t>(frame.begin(), frame.end() - 1));
      ++bad_crc_sent;
      send_raw(emulator.port(), std::vector<std::uint8_t>(200, 0x4D));
      c.voltage_v[0] = std::nanf("");
      rf::encode_command(c, frame);
      send_raw(emulator.port(), frame);
      malformed_sent += 2;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const std::string log = emulator.stop();
  EXPECT_EQ(invalid, 0);
  EXPECT_EQ(Emulator::field(log, "crc_errors"), static_cast<std::uint64_t>(bad_crc_sent));
  EXPECT_EQ(Emulator::field(log, "malformed"), static_cast<std::uint64_t>(malformed_sent));
  EXPECT_EQ(Emulator::field(log, "applied"), 601u);  // 600 ticks + the final de-energise
}

TEST(UdpRig, BoardWatchdogDeEnergisesAndLatchesUntilTheHostDeEnergises) {
  Emulator emulator({"--watchdog-ms", "100"});
  UdpRig rig(options_for(emulator));
  core::PlantSignals s;
  auto tick = [&](double v) {
    const bool valid = rig.read(s);
    rig.write(std::span<const double>(&v, 1));
    rig.finish_tick(1e-4);
    return valid;
  };
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(tick(10.0));
  ASSERT_TRUE(rig.read(s));
  EXPECT_TRUE(rig.device_status() & rf::status_bits::kEnergised);
  const double current_before_a = s.coil_current_a[0];
  EXPECT_GT(current_before_a, 0.1);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // the host stalls
  const double v = 10.0;
  rig.write(std::span<const double>(&v, 1));
  rig.finish_tick(1e-4);  // the host wakes and drives again: too late
  ASSERT_TRUE(tick(10.0));
  EXPECT_TRUE(rig.device_status() & rf::status_bits::kWatchdogTripped);
  EXPECT_FALSE(rig.device_status() & rf::status_bits::kEnergised);
  EXPECT_EQ(rig.counters().device_trips, 1u);
  // Still latched: 20 ms of energised commands and the coil current only decays (L/R ≈ 3 ms).
  for (int k = 0; k < 200; ++k) ASSERT_TRUE(tick(10.0));
  ASSERT_TRUE(rig.read(s));
  EXPECT_TRUE(rig.device_status() & rf::status_bits::kWatchdogTripped);
  EXPECT_LT(s.coil_current_a[0], 0.05 * current_before_a);
  // A de-energised command clears the latch; then the drive works again.
  rig.write(std::vector<double>{0.0});
  rig.finish_tick(1e-4);
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(tick(10.0));
  ASSERT_TRUE(rig.read(s));
  EXPECT_FALSE(rig.device_status() & rf::status_bits::kWatchdogTripped);
  EXPECT_TRUE(rig.device_status() & rf::status_bits::kEnergised);
  EXPECT_GT(s.coil_current_a[0], 0.5 * current_before_a);
  // ESTOP: de-energised at once, whatever the host sends next, until it de-energises.
  rig.estop();
  rig.write(std::vector<double>{10.0});
  rig.finish_tick(1e-4);
  ASSERT_TRUE(rig.read(s));
  EXPECT_TRUE(rig.device_status() & rf::status_bits::kEstopLatched);
  EXPECT_FALSE(rig.device_status() & rf::status_bits::kEnergised);
  EXPECT_EQ(rig.counters().device_trips, 2u);
  const std::string log = emulator.stop();
  EXPECT_EQ(Emulator::field(log, "watchdog_trips"), 1u);
  EXPECT_EQ(Emulator::field(log, "estops"), 1u);
}

TEST(UdpRig, LateSamplesAreCountedAndNeverUsed) {
  // Replies 100 ms late against a 2 ms timeout: a tick gets its sample in time only if the
  // test itself stalled for ~100 ms between sending and waiting, so the identities below
  // hold whatever the machine does, and nearly every tick is lost.
  Emulator emulator({"--delay-us", "100000", "--watchdog-ms", "10000"});
  UdpRig rig(options_for(emulator, 2'000'000));
  core::PlantSignals s;
  ASSERT_TRUE(rig.read(s));  // the SYNC reply is never delayed
  double held_gap_m = s.gap_m[0];
  const double v = 20.0;
  constexpr int kTicks = 8;
  for (int k = 0; k < kTicks; ++k) {
    rig.write(std::span<const double>(&v, 1));
    rig.finish_tick(1e-4);
    if (rig.read(s)) {
      held_gap_m = s.gap_m[0];
    } else {
      ASSERT_EQ(s.gap_m[0], held_gap_m) << "a late tick must hold the last accepted sample";
    }
  }
  rig.write(std::span<const double>(&v, 1));
  rig.finish_tick(1e-4);                                         // asks for sample kTicks + 1
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));  // 9 × 100 ms have passed
  rig.drain();
  const UdpRigCounters& c = rig.counters();
  EXPECT_GE(c.lost, static_cast<std::uint64_t>(kTicks / 2));
  EXPECT_EQ(c.late, c.lost) << "every lost sample arrived later and was refused";
  // SYNC, the ticks that got theirs, and the last one, which drain() found awaited.
  EXPECT_EQ(c.samples_received, 1u + kTicks - c.lost + 1u);
  EXPECT_EQ(c.duplicate + c.out_of_order + c.crc_errors + c.malformed, 0u);
}

TEST(UdpRig, SyncLetsANewHostTakeOverTheBoard) {
  Emulator emulator({"--watchdog-ms", "10000"});
  for (int host = 0; host < 2; ++host) {
    UdpRig rig(options_for(emulator));
    core::PlantSignals s;
    for (int k = 0; k < 50; ++k) {
      ASSERT_TRUE(rig.read(s)) << "host " << host << " tick " << k;
      rig.write(std::vector<double>{5.0});
      rig.finish_tick(1e-4);
    }
    EXPECT_EQ(rig.counters().out_of_order, 0u);
    EXPECT_EQ(rig.counters().lost, 0u);
  }
  const std::string log = emulator.stop();
  EXPECT_EQ(Emulator::field(log, "syncs"), 2u);
  EXPECT_EQ(Emulator::field(log, "stale"), 0u);
  EXPECT_EQ(Emulator::field(log, "applied"), 102u);  // 2 × (50 ticks + final de-energise)
}

TEST(UdpRig, TheTickPathAllocatesNothingWhateverArrives) {
  Emulator emulator({"--drop-rate", "0.1", "--corrupt-rate", "0.1", "--duplicate-rate", "0.1",
                     "--seed", "11", "--watchdog-ms", "10000"});
  UdpRig rig(options_for(emulator, 20'000'000));
  core::PlantSignals s;
  const std::array<double, 1> v{3.0};
  {
    maglev::testing::LimitMalloc guard;
    for (int k = 0; k < 500; ++k) {
      rig.read(s);
      rig.write(v);
      rig.finish_tick(1e-4);
    }
  }
  // Every kind of datagram went through that path.
  EXPECT_GT(rig.counters().lost, 0u);
  EXPECT_GT(rig.counters().crc_errors, 0u);
  EXPECT_GT(rig.counters().duplicate, 0u);
}

TEST(UdpRig, NoBoardNoStart) {
  // A port nobody serves: bind one, close it, and ask there.
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  UdpRigOptions o;
  o.port = ntohs(addr.sin_port);
  o.connect_timeout_s = 0.3;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THROW(UdpRig rig(o), std::runtime_error);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

TEST(UdpRig, DeviceAddressParsing) {
  std::string host;
  std::uint16_t port = 0;
  parse_device_address("10.0.0.7:47000", host, port);
  EXPECT_EQ(host, "10.0.0.7");
  EXPECT_EQ(port, 47000);
  EXPECT_THROW(parse_device_address("10.0.0.7", host, port), std::invalid_argument);
  EXPECT_THROW(parse_device_address("10.0.0.7:0", host, port), std::invalid_argument);
  EXPECT_THROW(parse_device_address("10.0.0.7:70000", host, port), std::invalid_argument);
  EXPECT_THROW(parse_device_address(":47000", host, port), std::invalid_argument);
  EXPECT_THROW(parse_device_address("host:47x", host, port), std::invalid_argument);
}

}  // namespace
}  // namespace maglev::plant_server
