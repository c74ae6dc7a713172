// The loop end to end with the plant behind real rig I/O: plant_server --io udp drives
// maglev-rig-emulator over a loopback socket (RIG_PROTOCOL.md) in lockstep, the servo
// controller_node levitates the ball through it, the supervisor arms, levitates and lands.
// The same check as test_loop_integration.cpp's hold: |gap − ref| < 1 % after settling,
// no deadline miss, and every tick went through one frame exchange with the board.
#include <signal.h>

#include <cmath>
#include <iostream>
#include <regex>

#include "system_fixture.h"

namespace maglev::testing {
namespace {

namespace wire = transport::wire;

class UdpLoop : public SystemTest {
 protected:
  /// The board first: plant_server refuses to start without one.
  std::uint16_t start_emulator(const std::vector<std::string>& faults = {}) {
    std::vector<std::string> argv{binary("maglev-rig-emulator"), "--rig",
                                  source_file("config/rigs/ball.yaml"), "--port", "0",
                                  // A lockstep plant on a loaded machine may stall for far
                                  // longer than a real board's watchdog would allow.
                                  "--watchdog-ms", "5000"};
    argv.insert(argv.end(), faults.begin(), faults.end());
    processes_["emulator"] = std::make_unique<Process>("emulator", argv, work_dir_.string(),
                                                       (work_dir_ / "emulator.log").string());
    std::uint16_t port = 0;
    const bool up = wait_until(
        [&] {
          std::smatch m;
          const std::string log = processes_["emulator"]->log();
          if (!std::regex_search(log, m, std::regex("listening on 127\\.0\\.0\\.1:([0-9]+)")))
            return false;
          port = static_cast<std::uint16_t>(std::stoi(m[1]));
          return true;
        },
        20);
    EXPECT_TRUE(up) << "emulator did not start";
    return port;
  }
  void start_udp_plant(std::uint16_t port, const std::string& io_timeout_us = "500000") {
    processes_["plant_server"] = std::make_unique<Process>(
        "plant_server",
        std::vector<std::string>{
            binary("plant_server"), "--rig", source_file("config/rigs/ball.yaml"), "--mode",
            "lockstep", "--lockstep-timeout", "0.5", "--io", "udp", "--device",
            "127.0.0.1:" + std::to_string(port), "--io-timeout-us", io_timeout_us},
        work_dir_.string(), (work_dir_ / "plant_server.log").string());
    ASSERT_TRUE(wait_until([&] { return observer_->state().last_plant_seq() > 0; }, 30))
        << "the supervisor never heard from the plant";
    observer_->watch_plant(*participant_);
  }
  static std::uint64_t field(const std::string& log, const std::string& name) {
    std::smatch m;
    if (!std::regex_search(log, m, std::regex(" " + name + "=([0-9]+)"))) return ~0ull;
    return std::stoull(m[1]);
  }
};

TEST_F(UdpLoop, LevitatesTheEmulatedBallThroughRigIo) {
  start_supervisor();
  ASSERT_TRUE(wait_until([&] { return observer_->state().heartbeat() > 0; }, 20))
      << "no supervisor heartbeat";
  const std::uint16_t port = start_emulator();
  ASSERT_NE(port, 0);
  start_udp_plant(port);
  start_controller("servo", "config/controllers/ball_servo.yaml");
  arm();
  ASSERT_EQ(ctl({"levitate"}).exit_code, 0);
  const std::uint64_t lev = wait_for_levitation(30);
  ASSERT_NE(lev, 0u) << "never levitated";
  // 1.4 mm ramp at 4 mm/s, then settle: 1.5 s; then hold for 2 s of plant time.
  const std::uint64_t hold_from = lev + 15000, hold_to = hold_from + 20000;
  ASSERT_TRUE(wait_until([&] { return observer_->last_seq() >= hold_to; }, 240));
  const auto ticks = observer_->ticks();
  double worst = 0.0;
  std::size_t checked = 0;
  for (const auto& t : ticks) {
    if (t.seq < hold_from || t.seq > hold_to) continue;
    ASSERT_EQ(t.plant_mode, wire::PLANT_MODE_LEVITATE) << "tick " << t.seq;
    ASSERT_FALSE(t.flags & wire::SAMPLE_FLAG_HOLDING) << "held tick " << t.seq;
    worst = std::max(worst, std::abs(t.gap_m - t.reference_m) / t.reference_m);
    ++checked;
  }
  EXPECT_EQ(checked, hold_to - hold_from + 1) << "ticks missing from plant/trace";
  EXPECT_LT(worst, 0.01) << "gap error over 2 s of levitation through rig I/O";
  std::cout << "udp rig: worst |gap - ref| / ref over 2 s = " << worst * 100 << " %\n";

  ASSERT_EQ(ctl({"land"}).exit_code, 0);
  ASSERT_EQ(ctl({"wait", "idle", "--timeout", "60"}, 70).exit_code, 0);
  Process& plant = *processes_["plant_server"];
  plant.signal(SIGINT);
  ASSERT_EQ(plant.wait(30), 0) << plant.log();
  Process& emulator = *processes_["emulator"];
  emulator.signal(SIGINT);
  ASSERT_EQ(emulator.wait(30), 0) << emulator.log();
  const std::string host = plant.log(), board = emulator.log();
  const auto summary = host.rfind("rig I/O");
  ASSERT_NE(summary, std::string::npos) << host;
  std::cout << "plant_server: " << host.substr(summary, host.find('\n', summary) - summary) << "\n";
  // Every plant tick was one COMMAND the board applied, and no frame went astray.
  EXPECT_EQ(field(host, "lost"), 0u);
  EXPECT_EQ(field(host, "crc_errors"), 0u);
  EXPECT_EQ(field(host, "malformed"), 0u);
  EXPECT_EQ(field(host, "out_of_order"), 0u);
  EXPECT_EQ(field(board, "missed_ticks"), 0u);
  EXPECT_EQ(field(board, "watchdog_trips"), 0u);
  EXPECT_GE(field(board, "applied"), hold_to);
  // The host's figure is logged before its final de-energising frame goes out.
  EXPECT_EQ(field(host, "frames_sent") + 1, field(board, "applied") + field(board, "syncs"));
}

TEST_F(UdpLoop, LostSamplesAreHeldTicksAndTheBallStaysUp) {
  start_supervisor();
  ASSERT_TRUE(wait_until([&] { return observer_->state().heartbeat() > 0; }, 20))
      << "no supervisor heartbeat";
  // 0.3 % of the board's samples never arrive (1 % would trip the supervisor's deadline-miss
  // rate limit, and it would land the ball: right, but not this test). A short sample
  // timeout, so that a lost one costs the lockstep run 20 ms, not 500.
  const std::uint16_t port = start_emulator({"--drop-rate", "0.003", "--seed", "5"});
  ASSERT_NE(port, 0);
  start_udp_plant(port, "20000");
  start_controller("servo", "config/controllers/ball_servo.yaml");
  arm();
  ASSERT_EQ(ctl({"levitate"}).exit_code, 0);
  const std::uint64_t lev = wait_for_levitation(30);
  ASSERT_NE(lev, 0u) << "never levitated";
  const std::uint64_t hold_from = lev + 15000, hold_to = hold_from + 20000;
  ASSERT_TRUE(wait_until([&] { return observer_->last_seq() >= hold_to; }, 280));
  double worst = 0.0;
  std::uint64_t held = 0;
  for (const auto& t : observer_->ticks()) {
    if (t.seq < lev || t.seq > hold_to) continue;
    ASSERT_EQ(t.plant_mode, wire::PLANT_MODE_LEVITATE) << "the guard took over at " << t.seq;
    if (t.flags & wire::SAMPLE_FLAG_HOLDING) ++held;
    if (t.seq >= hold_from)
      worst = std::max(worst, std::abs(t.gap_m - t.reference_m) / t.reference_m);
  }
  EXPECT_LT(worst, 0.01) << "gap error over 2 s of levitation with 0.3 % sample loss";
  // ~100 samples lost while levitating: each costs one held tick.
  EXPECT_GT(held, 40u);
  std::cout << "udp rig with 0.3 % loss: " << held
            << " held ticks while levitating, worst |gap - ref| / ref = " << worst * 100 << " %\n";
  Process& plant = *processes_["plant_server"];
  plant.signal(SIGINT);  // lands under the guard, then exits
  ASSERT_EQ(plant.wait(60), 0) << plant.log();
  Process& emulator = *processes_["emulator"];
  emulator.signal(SIGINT);
  ASSERT_EQ(emulator.wait(30), 0) << emulator.log();
  const std::string host = plant.log(), board = emulator.log();
  // Exact but for the replies to the last command or two, which no tick read any more.
  EXPECT_LE(field(host, "lost"), field(board, "dropped") + field(host, "late"));
  EXPECT_GE(field(host, "lost") + 2, field(board, "dropped") + field(host, "late"));
  EXPECT_EQ(field(host, "invalid_samples"), field(host, "lost"));
  EXPECT_GE(field(host, "lost"), held);
  EXPECT_EQ(field(host, "crc_errors") + field(host, "malformed") + field(host, "out_of_order"), 0u);
}

}  // namespace
}  // namespace maglev::testing
