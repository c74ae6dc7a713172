// PlantLoop with a rig whose samples are sometimes invalid (lost or corrupt I/O frames, as
// UdpRig reports them): the answer to a held sample is never applied, each invalid sample
// costs exactly one held tick, consecutive ones hand the rig to the guard after hold_ticks,
// and the guard does not run its safety controller on frozen data.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <random>

#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "plant_server/plant_loop.h"

namespace maglev::plant_server {
namespace {

constexpr std::uint32_t kPd = 101;

/// A simulated ball behind a link that loses the samples `lost(k)` selects: those reads
/// return false and repeat the previous measurement, exactly as UdpRig does.
class LossyRig final : public RigBackend {
 public:
  LossyRig(const core::BallParameters& ball, std::function<bool(std::uint64_t)> lost)
      : sim_(std::make_unique<core::BallPlant>(ball)), lost_(std::move(lost)) {}
  std::string_view kind() const override { return "lossy"; }
  int channel_count() const override { return 1; }
  bool read(core::PlantSignals& signals) override {
    const bool valid = !lost_(tick_++);
    if (valid) sim_.read(held_);
    signals.gap_m = held_.gap_m;
    signals.coil_current_a = held_.coil_current_a;
    return valid;
  }
  void write(std::span<const double> v) override { sim_.write(v); }
  void finish_tick(double dt_s) override { sim_.finish_tick(dt_s); }
  double true_gap_m() const {
    core::PlantSignals s;
    sim_.model().measure(s);
    return s.gap_m[0];
  }

 private:
  SimulatedRig sim_;
  std::function<bool(std::uint64_t)> lost_;
  core::PlantSignals held_;
  std::uint64_t tick_ = 0;
};

struct Harness {
  core::BallParameters ball;
  std::function<bool(std::uint64_t)> lost = [](std::uint64_t) { return false; };
  LossyRig rig{ball, [this](std::uint64_t k) { return lost(k); }};
  std::unique_ptr<PlantLoop> loop;
  CommandMailbox mailbox;
  Directive directive;
  core::PdController pd{core::design_ball_pd(ball)};
  std::uint64_t k = 0;
  TickRecord last;

  Harness() {
    LoopSettings settings;
    settings.guard.hold_ticks = 50;
    settings.support_gap_m.fill(ball.support_gap_m);
    loop = std::make_unique<PlantLoop>(rig, std::make_unique<core::PdController>(pd), settings);
  }
  const TickRecord& tick() {
    last = loop->prepare(k, directive, mailbox, true, false);
    std::array<double, 1> v{};
    pd.track(last.signals);
    pd.step(last.signals, v);  // the controller answers whatever it was sent, held or not
    mailbox.post(kPd, last.signals.seq, 1, v.data(), static_cast<std::int64_t>(k));
    loop->apply();
    ++k;
    return last;
  }
  void run(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / 1e-4); ++i) tick();
  }
  void levitate() {
    for (PlantMode mode : {PlantMode::kArmed, PlantMode::kLevitate}) {
      directive.directive_seq += 1;
      directive.mode = mode;
      directive.active_key = kPd;
      directive.reference_target_m.fill(ball.operating_gap_m);
      directive.reference_rate_m_s = 0.004;
      run(mode == PlantMode::kArmed ? 0.01 : 1.0);
    }
    ASSERT_NEAR(rig.true_gap_m(), ball.operating_gap_m, 0.01 * ball.operating_gap_m);
  }
};

TEST(PlantLoopIo, OneInvalidSampleCostsExactlyTheTickThatWouldUseIt) {
  Harness h;
  h.levitate();
  const std::uint64_t j = h.k + 5;
  h.lost = [j](std::uint64_t t) { return t == j; };
  while (h.k < j) ASSERT_TRUE(h.tick().command_applied);
  const auto at_j = h.tick();  // y_j is held, but u_j answers the valid y_{j-1}
  EXPECT_FALSE(at_j.sample_valid);
  EXPECT_TRUE(at_j.command_applied);
  EXPECT_FALSE(at_j.deadline_miss);
  const auto next = h.tick();  // the answer to the held y_j is not applied
  EXPECT_TRUE(next.sample_valid);
  EXPECT_TRUE(next.deadline_miss);
  EXPECT_TRUE(next.flags & tick_flags::kHolding);
  EXPECT_EQ(next.signals.applied_voltage_v[0], at_j.signals.applied_voltage_v[0]);
  EXPECT_TRUE(h.tick().command_applied);
  EXPECT_EQ(h.loop->invalid_samples(), 1u);
  EXPECT_EQ(h.loop->guard_engagements(), 0u);
}

TEST(PlantLoopIo, ScatteredLossIsHeldOverAndTheBallStaysUp) {
  Harness h;
  h.levitate();
  std::mt19937_64 rng(3);
  h.lost = [&rng](std::uint64_t) { return rng() % 100 < 2; };  // 2 % of samples lost
  h.run(2.0);
  EXPECT_GT(h.loop->invalid_samples(), 250u);
  EXPECT_EQ(h.loop->guard_engagements(), 0u);
  EXPECT_EQ(h.last.mode, PlantMode::kLevitate);
  EXPECT_NEAR(h.rig.true_gap_m(), h.ball.operating_gap_m, 0.01 * h.ball.operating_gap_m);
}

TEST(PlantLoopIo, ConsecutiveInvalidSamplesHandTheRigToTheGuard) {
  Harness h;
  h.levitate();
  const std::uint64_t from = h.k;
  h.lost = [from](std::uint64_t t) { return t >= from; };  // the sensor link dies
  EXPECT_FALSE(h.tick().deadline_miss);                    // u answers the last valid sample
  for (int i = 1; i < 50; ++i) {
    const auto& r = h.tick();
    ASSERT_TRUE(r.deadline_miss) << i;
    ASSERT_EQ(r.mode, PlantMode::kLevitate) << "guard too early at " << i;
  }
  EXPECT_TRUE(h.tick().guard_engaged);  // the 50th tick without a usable answer
  EXPECT_EQ(h.last.mode, PlantMode::kFallback);
  // Blind, the guard ramps the drive down instead of running its controller on frozen data.
  double previous = std::abs(h.last.signals.applied_voltage_v[0]);
  for (int i = 0; i < 100; ++i) {
    const double v = std::abs(h.tick().signals.applied_voltage_v[0]);
    ASSERT_LT(v, previous) << "tick " << i << " of the blind fallback";
    previous = v;
  }
  // The link comes back: the safety controller lands the ball and the loop de-energises.
  h.lost = [](std::uint64_t) { return false; };
  h.run(2.0);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
  EXPECT_EQ(h.last.signals.applied_voltage_v[0], 0.0);
  EXPECT_NEAR(h.rig.true_gap_m(), h.ball.support_gap_m, 1e-4);
}

}  // namespace
}  // namespace maglev::plant_server
