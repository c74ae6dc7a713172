// The emulated board's sequence rules and watchdog (RIG_PROTOCOL.md "Sequence rules",
// "Device watchdog"), in-process with a fake clock: compared with a twin plant driven the
// way the protocol says the board must drive it.
#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "core/ball/ball_plant.h"
#include "plant_server/rig_emulator/rig_device.h"
#include "plant_server/rig_frames.h"

namespace maglev::plant_server {
namespace {

namespace rf = rig_frames;
constexpr double kTs = 1e-4;
constexpr std::int64_t kWatchdog_ns = 5'000'000;  // 5 ms = 50 ticks

struct Board {
  core::BallParameters ball;
  RigDevice device{std::make_unique<core::BallPlant>(ball), kTs, kWatchdog_ns};
  core::BallPlant twin{ball};
  std::int64_t now_ns = 1'000'000'000;

  Board() { twin.reset_to_rest(); }
  /// Sends one frame; returns the decoded reply, if any.
  std::optional<rf::Sample> send(std::uint64_t seq, float v, std::uint8_t flags) {
    rf::Command c;
    c.seq = seq;
    c.flags = flags;
    c.channel_count = 1;
    c.voltage_v[0] = v;
    std::array<std::uint8_t, rf::kMaxFrameBytes> in{}, out{};
    const std::size_t n = rf::encode_command(c, in);
    const std::size_t r = device.handle(std::span(in.data(), n), now_ns, out);
    if (r == 0) return std::nullopt;
    rf::Sample s;
    EXPECT_EQ(rf::decode_sample(std::span(out.data(), r), 1, s), rf::DecodeError::kOk);
    return s;
  }
  std::optional<rf::Sample> drive(std::uint64_t seq, float v) {
    return send(seq, v, v != 0.0f ? rf::command_flags::kEnergise : 0);
  }
  void twin_tick(double v) {
    const std::array<double, 1> u{v};
    twin.advance(u, kTs);
  }
  float twin_current() const {
    core::PlantSignals s;
    twin.measure(s);
    return static_cast<float>(s.coil_current_a[0]);
  }
};

TEST(RigDevice, SyncAnswersWithoutAdvancingAndCommandsAnswerTheNextTick) {
  Board b;
  auto s = b.send(0, 0.0f, rf::command_flags::kSync);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->seq, 0u);
  EXPECT_EQ(b.device.plant().time_s(), 0.0);
  s = b.drive(0, 5.0f);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->seq, 1u);
  EXPECT_TRUE(s->status & rf::status_bits::kEnergised);
  b.twin_tick(5.0);
  EXPECT_EQ(s->current_a[0], b.twin_current());
}

TEST(RigDevice, StaleCommandsNeverDriveATickTwice) {
  Board b;
  b.send(0, 0.0f, rf::command_flags::kSync);
  for (std::uint64_t k = 0; k < 10; ++k) {
    ASSERT_TRUE(b.drive(k, 5.0f));
    b.twin_tick(5.0);
    EXPECT_FALSE(b.drive(k, 30.0f)) << "a duplicate is not answered";
    EXPECT_FALSE(b.drive(0, 30.0f)) << "nor a replay";
  }
  EXPECT_EQ(b.device.counters().stale, 20u);
  const auto s = b.drive(10, 5.0f);
  b.twin_tick(5.0);
  EXPECT_EQ(s->current_a[0], b.twin_current());
}

TEST(RigDevice, LostCommandsAreFilledWithTheHeldDrive) {
  Board b;
  b.send(0, 0.0f, rf::command_flags::kSync);
  for (std::uint64_t k = 0; k < 5; ++k) {
    b.drive(k, 8.0f);
    b.twin_tick(8.0);
  }
  // Commands 5..9 are lost: the board holds 8 V over those ticks, then applies 2 V.
  const auto s = b.drive(10, 2.0f);
  for (int i = 0; i < 5; ++i) b.twin_tick(8.0);
  b.twin_tick(2.0);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->seq, 11u);
  EXPECT_TRUE(s->status & rf::status_bits::kCommandGap);
  EXPECT_EQ(s->current_a[0], b.twin_current());
  EXPECT_EQ(b.device.counters().missed_ticks, 5u);
  EXPECT_FALSE(b.drive(11, 2.0f)->status & rf::status_bits::kCommandGap);
}

TEST(RigDevice, AGapLongerThanTheWatchdogDeEnergisesAndLatches) {
  Board b;
  b.send(0, 0.0f, rf::command_flags::kSync);
  b.drive(0, 8.0f);
  b.twin_tick(8.0);
  const auto s = b.drive(201, 8.0f);  // 200 ticks lost = 20 ms > 5 ms
  for (int i = 0; i < 50; ++i) b.twin_tick(8.0);
  for (int i = 0; i < 151; ++i) b.twin_tick(0.0);  // then de-energised, this command too
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->status & rf::status_bits::kWatchdogTripped);
  EXPECT_FALSE(s->status & rf::status_bits::kEnergised);
  EXPECT_EQ(s->current_a[0], b.twin_current());
  EXPECT_EQ(b.device.counters().watchdog_trips, 1u);
}

TEST(RigDevice, WallClockWatchdogNeedsADeEnergisedCommandToClear) {
  Board b;
  b.send(0, 0.0f, rf::command_flags::kSync);
  b.drive(0, 8.0f);
  b.now_ns += kWatchdog_ns - 1;
  b.device.poll(b.now_ns);
  EXPECT_TRUE(b.device.energised()) << "tripped early";
  b.now_ns += 2;
  b.device.poll(b.now_ns);
  EXPECT_FALSE(b.device.energised());
  EXPECT_TRUE(b.device.latched());
  EXPECT_FALSE(b.drive(1, 8.0f)->status & rf::status_bits::kEnergised);  // still latched
  EXPECT_TRUE(b.drive(2, 0.0f));  // the host acknowledges: coils off
  EXPECT_FALSE(b.device.latched());
  EXPECT_TRUE(b.drive(3, 8.0f)->status & rf::status_bits::kEnergised);
}

TEST(RigDevice, EstopIsHonouredWhateverItsSeq) {
  Board b;
  b.send(0, 0.0f, rf::command_flags::kSync);
  b.drive(0, 8.0f);
  EXPECT_FALSE(b.send(12345, 0.0f, rf::command_flags::kEstop)) << "ESTOP is not answered";
  EXPECT_FALSE(b.device.energised());
  const auto s = b.drive(1, 8.0f);
  EXPECT_TRUE(s->status & rf::status_bits::kEstopLatched);
  EXPECT_FALSE(s->status & rf::status_bits::kEnergised);
  EXPECT_EQ(b.device.counters().estops, 1u);
}

TEST(RigDevice, RejectedDatagramsChangeNothing) {
  Board b;
  b.send(0, 0.0f, rf::command_flags::kSync);
  std::array<std::uint8_t, rf::kMaxFrameBytes> out{};
  const std::vector<std::uint8_t> junk(40, 0xAB);
  EXPECT_EQ(b.device.handle(junk, b.now_ns, out), 0u);
  rf::Command c;
  c.seq = 0;
  c.flags = rf::command_flags::kEnergise;
  c.channel_count = 1;
  c.voltage_v[0] = 30.0f;
  std::array<std::uint8_t, rf::kMaxFrameBytes> frame{};
  const std::size_t n = rf::encode_command(c, frame);
  frame[25] ^= 0x01;
  EXPECT_EQ(b.device.handle(std::span(frame.data(), n), b.now_ns, out), 0u);
  EXPECT_EQ(b.device.counters().crc_errors + b.device.counters().malformed, 2u);
  EXPECT_EQ(b.device.plant().time_s(), 0.0);
  EXPECT_FALSE(b.device.energised());
}

}  // namespace
}  // namespace maglev::plant_server
