// Where the scenario's multisine enters the loop (plant_loop.h, set_injection): added to the
// active controller's guarded command on its way to the coil, only while levitating, clamped by
// the guard again, and never shown to the controllers as part of the applied voltage.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/injection.h"
#include "plant_server/plant_loop.h"
#include "tests/common/limit_malloc.h"
#include "tests/plant_server/ball_loop.h"

namespace maglev::plant_server {
namespace {

using testing::BallLoop;
using testing::kPd;

/// The rig under the loop, recording what the loop writes to it.
class WriteProbe final : public RigBackend {
 public:
  explicit WriteProbe(RigBackend& inner) : inner_(inner) {}
  std::string_view kind() const override { return inner_.kind(); }
  int channel_count() const override { return inner_.channel_count(); }
  bool read(core::PlantSignals& s) override { return inner_.read(s); }
  void write(std::span<const double> v) override {
    written_v = v[0];
    inner_.write(v);
  }
  void finish_tick(double dt_s) override { inner_.finish_tick(dt_s); }
  double written_v = 0.0;

 private:
  RigBackend& inner_;
};

core::Multisine injection(double amplitude_v, double start_s = 0.0) {
  core::MultisineInjection spec;
  spec.channel = 0;
  spec.amplitude_v = amplitude_v;
  spec.period_s = 0.1;
  spec.harmonics = core::harmonics_in_band(spec.period_s, 10.0, 300.0);
  spec.start_s = start_s;
  return core::Multisine(spec, 1e-4);
}

struct InjectedBall {
  BallLoop h;
  std::unique_ptr<WriteProbe> probe;
  explicit InjectedBall(core::Multisine d, BallLoop::Options options = {}) : h(options) {
    // Rebuild the loop over the probe, with the harness's settings and fallback law.
    probe = std::make_unique<WriteProbe>(*h.rig);
    h.loop = std::make_unique<PlantLoop>(*probe, nullptr, h.loop->settings());
    h.loop->set_injection(std::move(d));
  }
};

TEST(PlantLoopInjection, AddsTheMultisineToTheCoilOnlyWhileLevitating) {
  InjectedBall b(injection(0.05));
  BallLoop& h = b.h;
  h.send(PlantMode::kArmed, kPd);
  for (int i = 0; i < 200; ++i) {
    const TickRecord& r = h.tick();
    EXPECT_EQ(r.injection_v, 0.0);
    EXPECT_EQ(b.probe->written_v, 0.0) << "ARMED holds the coils at 0 V";
  }
  h.send(PlantMode::kLevitate, kPd);
  h.run_for(0.8);
  const core::Multisine& d = h.loop->injection();
  int checked = 0;
  for (int i = 0; i < 3000; ++i) {
    const TickRecord& r = h.tick();
    ASSERT_EQ(r.mode, PlantMode::kLevitate);
    const double expected_d = d.value_v(r.signals.seq);
    EXPECT_EQ(r.injection_v, expected_d);
    // The coil gets u + d; plant/sample and the controllers' track() see u alone.
    EXPECT_EQ(b.probe->written_v, r.signals.applied_voltage_v[0] + expected_d);
    checked += expected_d != 0.0 ? 1 : 0;
  }
  EXPECT_GT(checked, 2900);
  // Landing: the injection stops with LEVITATE.
  h.send(PlantMode::kLand, kPd);
  for (int i = 0; i < 100; ++i) {
    const TickRecord& r = h.tick();
    if (r.mode != PlantMode::kLevitate) {
      EXPECT_EQ(r.injection_v, 0.0);
      EXPECT_EQ(b.probe->written_v, r.signals.applied_voltage_v[0]);
    }
  }
}

TEST(PlantLoopInjection, TheGuardClampsTheSumAndFlagsIt) {
  InjectedBall b(injection(0.05));
  BallLoop& h = b.h;
  h.levitate(kPd, 0.8);
  // For 3 ms the controller asks for 29.9 V, 0.1 V below the guard's 30 V: u + d clips.
  h.override_v = 29.9;
  h.tick();  // the override reaches the coil one tick later (the answer to this sample)
  int clipped = 0, passed = 0;
  for (int i = 0; i < 30; ++i) {
    const TickRecord& r = h.tick();
    ASSERT_EQ(r.signals.applied_voltage_v[0], 29.9);
    EXPECT_LE(b.probe->written_v, 30.0);
    if (29.9 + r.injection_v > 30.0) {
      ++clipped;
      EXPECT_TRUE(r.flags & tick_flags::kClamped);
      EXPECT_EQ(b.probe->written_v, 30.0);
    } else {
      ++passed;
      EXPECT_FALSE(r.flags & tick_flags::kClamped);
      EXPECT_EQ(b.probe->written_v, 29.9 + r.injection_v);
    }
  }
  EXPECT_GT(clipped, 0);
  EXPECT_GT(passed, 0);
  h.override_v = std::nan("");
  h.run_for(0.5);
  EXPECT_EQ(h.last.mode, PlantMode::kLevitate);
}

TEST(PlantLoopInjection, StartsAtItsWindowAndIsRefusedOnAnotherRigShape) {
  InjectedBall b(injection(0.05, 1.0));
  b.h.levitate(kPd, 0.5);  // plant time ~0.51 s: before the window
  EXPECT_EQ(b.h.last.injection_v, 0.0);
  while (b.h.k < 10000) b.h.tick();
  b.h.run(10);
  EXPECT_NE(b.h.last.injection_v, 0.0);

  core::MultisineInjection spec = injection(0.05).spec();
  spec.channel = 1;  // the ball has one channel
  EXPECT_THROW(b.h.loop->set_injection(core::Multisine(spec, 1e-4)), std::invalid_argument);
  EXPECT_THROW(b.h.loop->set_injection(core::Multisine(injection(0.05).spec(), 2e-4)),
               std::invalid_argument);
}

TEST(PlantLoopInjection, TheInjectedTickAllocatesNothing) {
  InjectedBall b(injection(0.05));
  b.h.levitate(kPd, 0.5);
  {
    maglev::testing::LimitMalloc guard;
    b.h.run(5000);
  }
  EXPECT_EQ(b.h.last.mode, PlantMode::kLevitate);
  EXPECT_NE(b.h.last.injection_v, 0.0);
}

}  // namespace
}  // namespace maglev::plant_server
