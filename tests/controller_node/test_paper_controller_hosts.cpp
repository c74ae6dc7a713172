// Papers 001 and 002's controller types in the host, the way controller_node runs them (no DDS):
// the rig's PID host active, the paper's law in a second host in standby, answering every sample
// from the rig's simulator. The standby law must report shadow_ok (finite, within its limits) on
// every tick — for the zero-power law with its unstable controller pole too — and take over at
// tick N without a bump; after the switch the paper's steady state must be reached through the
// host.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "config/controller_registry.h"
#include "config/rig_config.h"
#include "controller_node/controller_host.h"
#include "core/plant_model.h"
#include "core/rigid_plants/amb_rotor.h"
#include "core/rigid_plants/magnet_plate_plant.h"
#include "transport/wire_types.h"

namespace maglev::controller_node {
namespace {

struct Hosted {
  config::ControllerConfig config;
  config::RigConfig rig;
};

Hosted load(const std::string& file) {
  Hosted h;
  h.config =
      config::load_controller(std::string(MAGLEV_SOURCE_DIR) + "/config/controllers/" + file);
  h.rig = config::load_design_rig(h.config);
  return h;
}

struct HostedSwitch {
  bool shadow_always_ok = true;  ///< the standby host's shadow_ok after every sample before N
  double worst_shadow_gap_v =
      0.0;              ///< largest |standby command − applied| in the last 0.1 s before N
  double bump_v = 0.0;  ///< |u_N − u_{N−1}|
  double max_step_before_v = 0.0;  ///< largest |u_k − u_{k−1}| in the 0.1 s before N
  core::PlantSignals last{};       ///< the plant's last sample
};

/// `pid_file` active, `law_file` in standby until tick `switch_at`, then active until `end`;
/// `force_n` on every channel from tick 0.
HostedSwitch run(const std::string& pid_file, const std::string& law_file, double force_n,
                 std::uint64_t switch_at, std::uint64_t end) {
  const Hosted pid_cfg = load(pid_file);
  const Hosted law_cfg = load(law_file);
  ControllerHost pid(config::make_controller(pid_cfg.config, pid_cfg.rig), "pid");
  ControllerHost law(config::make_controller(law_cfg.config, law_cfg.rig), "law");
  std::unique_ptr<core::PlantModel> plant = config::make_plant(law_cfg.rig);
  const int n = plant->channel_count();
  const std::vector<config::ChannelTravel>& travel = law_cfg.rig.travel;
  // Start levitated, at the operating point (make_plant gives the body at rest on its support).
  if (auto* rotor = dynamic_cast<core::AmbRotorPlant*>(plant.get())) rotor->reset_to_equilibrium();
  if (auto* plate = dynamic_cast<core::MagnetPlatePlant*>(plant.get())) {
    plate->reset_to_equilibrium(travel[0].operating_gap_m);
  }
  std::array<double, core::kMaxChannels> force{};
  force.fill(force_n);
  plant->set_disturbance_force_n(std::span<const double>(force.data(), n));

  HostedSwitch out;
  std::array<double, core::kMaxChannels> applied{}, previous{}, pid_answer{}, law_answer{};
  for (std::uint64_t k = 0; k < end; ++k) {
    const bool law_active = k >= switch_at;
    if (k > 0) applied = law_active ? law_answer : pid_answer;
    double step_v = 0.0;
    for (int c = 0; c < n; ++c) step_v = std::max(step_v, std::abs(applied[c] - previous[c]));
    if (k == switch_at) out.bump_v = step_v;
    if (k + 1000 > switch_at && k < switch_at) {
      out.max_step_before_v = std::max(out.max_step_before_v, step_v);
    }
    core::PlantSignals s;
    plant->measure(s);
    wire::PlantSample sample;
    sample.seq(k);
    sample.t_ns(static_cast<std::int64_t>(k) * 100000);
    sample.channel_count(static_cast<std::uint32_t>(n));
    for (int c = 0; c < n; ++c) {
      sample.gap_m()[c] = s.gap_m[c];
      sample.coil_current_a()[c] = s.coil_current_a[c];
      sample.reference_m()[c] = travel[static_cast<std::size_t>(c)].operating_gap_m;
      sample.applied_voltage_v()[c] = applied[c];
    }
    sample.active_controller_key(law_active ? law.key() : pid.key());
    sample.plant_mode(wire::PLANT_MODE_LEVITATE);
    if (const auto* c = pid.on_sample(sample, 0)) {
      for (int i = 0; i < n; ++i) pid_answer[i] = c->voltage_v()[i];
    }
    if (const auto* c = law.on_sample(sample, 0)) {
      for (int i = 0; i < n; ++i) law_answer[i] = c->voltage_v()[i];
    }
    if (!law_active && k > 0) {
      out.shadow_always_ok = out.shadow_always_ok && law.shadow_ok() && law.tracking() &&
                             law.state() == HostState::kStandby;
      if (k + 1000 > switch_at) {
        for (int i = 0; i < n; ++i) {
          out.worst_shadow_gap_v =
              std::max(out.worst_shadow_gap_v, std::abs(law_answer[i] - pid_answer[i]));
        }
      }
    }
    previous = applied;
    plant->advance(std::span<const double>(applied.data(), n), law_cfg.rig.sample_period_s);
    out.last = s;
  }
  EXPECT_EQ(law.counters().commands_withheld, 0u);
  EXPECT_FALSE(plant->is_landed());
  return out;
}

TEST(PaperControllerHosts, ZeroPowerShadowIsOkForSecondsAndTakesOverWithoutABump) {
  // 1 N away from the magnet (A0 = −1 N): the PID holds x = 0 with i = −A0/ki = 25 mA, zero
  // power then moves the rotor to x = −A0/ks = 25 µm with i = 0.
  const HostedSwitch r = run("amb_pid.yaml", "amb_zero_power.yaml", 1.0, 30000, 50000);
  const double current_a = r.last.coil_current_a[0];
  const double x_m = 5.0e-4 - r.last.gap_m[0];
  std::printf(
      "zero power in the host: shadow_ok on every one of 30000 standby ticks: %s; standby "
      "vs PID command in the last 0.1 s %.2e V; bump %.2e V (PID's own steps %.2e V); "
      "after 2 s: i = %.2e A, x = %.4e m (-A0/ks = 2.5e-05)\n",
      r.shadow_always_ok ? "yes" : "no", r.worst_shadow_gap_v, r.bump_v, r.max_step_before_v,
      current_a, x_m);
  EXPECT_TRUE(r.shadow_always_ok);
  EXPECT_LT(r.worst_shadow_gap_v, 1e-4);
  EXPECT_LT(r.bump_v, 1e-4);
  EXPECT_NEAR(current_a, 0.0, 1e-5);
  EXPECT_NEAR(x_m, 2.5e-5, 1e-8);
}

TEST(PaperControllerHosts, HinfDiaShadowIsOkAndTakesOverFromThePlatePid) {
  // 0.1 N extra load at every magnet: the PID integrates it, the DIA (no exact integrator, pole
  // −9.78e-3 rad/s) holds it with a sub-micrometre offset.
  const HostedSwitch r = run("plate_pid.yaml", "plate_hinf_dia.yaml", 0.1, 20000, 30000);
  std::printf(
      "DIA in the host: shadow_ok on every standby tick: %s; standby vs PID command in "
      "the last 0.1 s %.2e V; bump %.2e V; final gap %.5f mm\n",
      r.shadow_always_ok ? "yes" : "no", r.worst_shadow_gap_v, r.bump_v, r.last.gap_m[0] * 1e3);
  EXPECT_TRUE(r.shadow_always_ok);
  EXPECT_LT(r.bump_v, 1e-2);
  EXPECT_NEAR(r.last.gap_m[0], 5.0e-3, 1e-6);
}

}  // namespace
}  // namespace maglev::controller_node
