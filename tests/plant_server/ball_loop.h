#pragma once

// The ball in a PlantLoop, with its two controllers (PD and servo) hosted in the test and their
// answers posted to the mailbox as the DDS listener would; the rig's reads can be made to fail
// (a lost I/O frame). Shared by the loop's behaviour tests and its allocation tests, which
// build everything here, outside any guard, and run only tick() under it.

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>

#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "plant_server/plant_loop.h"
#include "plant_server/rig_backend.h"

namespace maglev::plant_server::testing {

inline constexpr std::uint32_t kPd = 101;
inline constexpr std::uint32_t kServo = 202;

/// The simulator, with reads that can be made to fail: signals then keep the last valid
/// sample, as RigBackend::read() promises.
class FlakyRig final : public RigBackend {
 public:
  explicit FlakyRig(std::unique_ptr<core::PlantModel> model) : sim_(std::move(model)) {}
  std::string_view kind() const override { return sim_.kind(); }
  int channel_count() const override { return sim_.channel_count(); }
  bool read(core::PlantSignals& signals) override {
    if (lost_reads > 0) {
      --lost_reads;
      return false;
    }
    return sim_.read(signals);
  }
  void write(std::span<const double> voltage_v) override { sim_.write(voltage_v); }
  void finish_tick(double dt_s) override { sim_.finish_tick(dt_s); }

  int lost_reads = 0;  // the next this many reads fail

 private:
  SimulatedRig sim_;
};

struct BallLoop {
  struct Options {
    bool with_fallback = true;
    double current_max_a = 3.0;
    core::VoltageLimits voltage_limits{};
  };

  core::BallParameters ball;
  std::unique_ptr<FlakyRig> rig;
  std::unique_ptr<PlantLoop> loop;
  CommandMailbox mailbox;
  Directive directive;
  std::unique_ptr<core::Controller> pd, servo;
  bool pd_alive = true, servo_alive = true;
  bool pd_nan = false;               // the PD answers NaN
  double override_v = std::nan("");  // when finite: what both controllers send instead
  bool supervisor_alive = true;
  std::uint64_t k = 0;
  TickRecord last;

  BallLoop() : BallLoop(Options{}) {}
  explicit BallLoop(const Options& options) {
    rig = std::make_unique<FlakyRig>(std::make_unique<core::BallPlant>(ball));
    LoopSettings settings;  // the guard's defaults: hold 50 ticks, 100 ticks to confirm touchdown
    settings.support_gap_m.fill(ball.support_gap_m);
    settings.current_max_a = options.current_max_a;
    settings.voltage_limits = options.voltage_limits;
    std::unique_ptr<core::Controller> fallback;
    if (options.with_fallback) {
      fallback = std::make_unique<core::PdController>(core::design_ball_pd(ball));
    }
    loop = std::make_unique<PlantLoop>(*rig, std::move(fallback), settings);
    pd = std::make_unique<core::PdController>(core::design_ball_pd(ball));
    servo = std::make_unique<core::ServoStateFeedbackController>(core::design_ball_servo(ball));
  }

  void answer(core::Controller& c, std::uint32_t key, const core::PlantSignals& s, bool nan) {
    std::array<double, 1> v{};
    c.track(s);
    c.step(s, v);
    if (std::isfinite(override_v)) v[0] = override_v;
    if (nan) v[0] = std::nan("");
    mailbox.post(key, s.seq, 1, v.data(), static_cast<std::int64_t>(s.seq));
  }
  const TickRecord& tick() {
    last = loop->prepare(k, directive, mailbox, supervisor_alive, false);
    if (pd_alive) answer(*pd, kPd, last.signals, pd_nan);
    if (servo_alive) answer(*servo, kServo, last.signals, false);
    loop->apply();
    ++k;
    return last;
  }
  void run(int ticks) {
    for (int i = 0; i < ticks; ++i) tick();
  }
  void run_for(double seconds) { run(static_cast<int>(seconds / 1e-4)); }
  /// Ticks until `mode` (at most `limit` ticks); the number it took.
  int run_until(PlantMode mode, int limit) {
    int i = 0;
    while (last.mode != mode && i < limit) {
      tick();
      ++i;
    }
    return i;
  }
  void send(PlantMode mode, std::uint32_t active, std::uint64_t switch_at = 0) {
    directive.directive_seq += 1;
    directive.mode = mode;
    directive.active_key = active;
    directive.switch_at_seq = switch_at;
    directive.reference_target_m.fill(ball.operating_gap_m);
    directive.reference_rate_m_s = 0.004;
  }
  double gap() const { return last.signals.gap_m[0]; }
  /// Arms with `key` active, levitates, and lets it rise and settle for `seconds` (1.4 mm at
  /// 4 mm/s: 0.35 s of ramp, then settling).
  void levitate(std::uint32_t key, double seconds = 0.8) {
    send(PlantMode::kArmed, key);
    run(100);
    send(PlantMode::kLevitate, key);
    run_for(seconds);
  }
};

}  // namespace maglev::plant_server::testing
