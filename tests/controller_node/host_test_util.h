#pragma once

// Helpers for the host tests: controllers from the shipped files, a scriptable fake law, and
// wire samples built from a simulated ball.

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "config/controller_registry.h"
#include "controller_node/controller_host.h"
#include "core/ball/ball_plant.h"

namespace maglev::controller_node::testing {

inline std::unique_ptr<core::Controller> shipped_controller(const std::string& file) {
  const config::ControllerConfig c =
      config::load_controller(std::string(MAGLEV_SOURCE_DIR) + "/config/controllers/" + file);
  return config::make_controller(c, config::load_design_rig(c));
}

/// A law whose output the test dictates, recording how the host drives it.
class FakeController final : public core::Controller {
 public:
  std::string_view kind() const override { return "fake"; }
  int channel_count() const override { return 1; }
  double sample_period_s() const override { return 1e-4; }
  const core::VoltageLimits& voltage_limits() const override { return limits_; }
  void reset() override { ++resets; }
  void step(const core::PlantSignals& s, std::span<double> voltage_v) override {
    ++steps;
    last_step_seq = s.seq;
    voltage_v[0] = output_v;
  }
  void track(const core::PlantSignals& s) override {
    ++tracks;
    tracked_before_step = tracks == steps + 1;
    last_tracked_applied_v = s.applied_voltage_v[0];
  }

  double output_v = 1.0;
  int resets = 0, steps = 0, tracks = 0;
  bool tracked_before_step = false;
  std::uint64_t last_step_seq = 0;
  double last_tracked_applied_v = 0.0;

 private:
  core::VoltageLimits limits_{-30.0, 30.0};
};

inline wire::PlantSample sample_at(std::uint64_t seq, double gap_m = 1.6e-3,
                                   std::uint32_t active_key = 0, double applied_v = 9.3) {
  wire::PlantSample s;
  s.seq(seq);
  s.t_ns(static_cast<std::int64_t>(seq) * 100000);
  s.channel_count(1);
  s.gap_m()[0] = gap_m;
  s.coil_current_a()[0] = 0.93;
  s.reference_m()[0] = 1.6e-3;
  s.applied_voltage_v()[0] = applied_v;
  s.active_controller_key(active_key);
  s.plant_mode(wire::PLANT_MODE_LEVITATE);
  return s;
}

/// The wire sample of tick `seq` of a simulated ball: y_k, r_k and u_k.
inline wire::PlantSample sample_of(const core::BallPlant& plant, std::uint64_t seq,
                                   double reference_m, double applied_v, std::uint32_t active_key) {
  core::PlantSignals measured;
  plant.measure(measured);
  wire::PlantSample s = sample_at(seq, measured.gap_m[0], active_key, applied_v);
  s.coil_current_a()[0] = measured.coil_current_a[0];
  s.reference_m()[0] = reference_m;
  return s;
}

inline std::int64_t fixed_clock_5us() { return 5000; }

}  // namespace maglev::controller_node::testing
