// The registry type of paper 001's H∞ DIA controller (config/hinf_dia_controller.h) loaded from
// the shipped file exactly as controller_node loads it: K_DIA of every magnet against eq. 21, the
// plate rig's simulator under it (step, plate swap), bumpless takeover from the plate's PID, and
// designs that fail (A1)–(A4).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <vector>

#include "config/controller_registry.h"
#include "config/hinf_dia_controller.h"
#include "config/rig_config.h"
#include "core/current_command_controller.h"
#include "core/rigid_plants/magnet_plate_plant.h"
#include "tests/common/limit_malloc.h"
#include "tests/control/controller_file_harness.h"

namespace maglev::config {
namespace {

using Complex = std::complex<double>;
using testing::controller_file;
using testing::expect_error;
using testing::load;
using testing::Loaded;
using testing::takeover;
using testing::Takeover;
using testing::Variant;

// --- paper 001: H∞ DIA --------------------------------------------------------------------------

std::vector<double> sorted_negated_real(const Eigen::VectorXcd& v) {
  std::vector<double> out;
  for (const Complex z : v) {
    EXPECT_LT(std::abs(z.imag()), 1e-6 * std::abs(z)) << z;
    out.push_back(-z.real());
  }
  std::sort(out.begin(), out.end());
  return out;
}

double rel(double got, double want) { return std::abs(got - want) / std::abs(want); }

TEST(HinfDiaControllerType, HinfDiaFromItsFileIsEq21OnEveryMagnet) {
  const Loaded l = load(controller_file("plate_hinf_dia.yaml"));
  EXPECT_EQ(l.law->kind(), "hinf_dia");
  EXPECT_EQ(l.law->channel_count(), 4);
  const std::vector<HinfDiaChannel> channels = design_hinf_dia(l.config, l.rig);
  ASSERT_EQ(channels.size(), 4u);
  // Eq. 21: K_DIA(s) = 1.96e6 (s + 7.48)(s + 49.3) / ((s + 6250)(s + 224)(s + 9.78e-3)).
  const std::vector<double> printed_poles{9.78e-3, 224.0, 6250.0};
  const std::vector<double> printed_zeros{7.48, 49.3};
  for (const HinfDiaChannel& c : channels) {
    const core::design::HinfResult& k = c.result;
    const std::vector<double> poles = sorted_negated_real(k.Ak.eigenvalues());
    // Zeros of Ck(sI − Ak)⁻¹Bk (Dk = 0, relative degree 1): eigenvalues of the zero dynamics
    // Ak − Bk·Ck·Ak·Bk/(Ck·Bk)... computed as the finite generalized eigenvalues of the pencil.
    const Eigen::Index n = k.Ak.rows();
    Eigen::MatrixXd S(n + 1, n + 1), E = Eigen::MatrixXd::Zero(n + 1, n + 1);
    S << k.Ak, k.Bk, k.Ck, k.Dk;
    E.topLeftCorner(n, n).setIdentity();
    Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ges(S, E);
    Eigen::VectorXcd finite(n + 1);
    Eigen::Index count = 0;
    for (Eigen::Index j = 0; j <= n; ++j) {
      if (std::abs(ges.betas()[j]) > 1e-12 * std::abs(ges.alphas()[j])) {
        finite[count++] = ges.alphas()[j] / ges.betas()[j];
      }
    }
    const std::vector<double> zeros = sorted_negated_real(finite.head(count));
    ASSERT_EQ(poles.size(), 3u);
    ASSERT_EQ(zeros.size(), 2u);
    const double gain = (k.Ck * k.Bk)(0, 0);
    EXPECT_DOUBLE_EQ(k.gamma, 1.0);
    for (int i = 0; i < 3; ++i) EXPECT_LT(rel(poles[i], printed_poles[i]), 0.03) << poles[i];
    for (int i = 0; i < 2; ++i) EXPECT_LT(rel(zeros[i], printed_zeros[i]), 0.03) << zeros[i];
    EXPECT_LT(rel(gain, 1.96e6), 0.03) << gain;
    EXPECT_NEAR(k.spectral_radius_XY, 3.2e-5, 0.1e-5);  // seeds README (A3)
    EXPECT_TRUE(k.a4_dia.passed) << k.a4_dia.message;
    for (const Complex p : k.closed_loop_poles) EXPECT_LT(p.real(), 0.0) << p;
    EXPECT_NEAR(c.operating_current_a, 0.3069, 1e-4);  // plate1.yaml: I from the force balance
    if (&c == &channels.front()) {
      std::printf(
          "K_DIA per magnet: poles -%.4g, -%.4g, -%.4g (eq. 21: -9.78e-3, -224, -6250); "
          "zeros -%.4g, -%.4g (-7.48, -49.3); gain %.4g (1.96e6); rho(XY) %.4g; %s\n",
          poles[0], poles[1], poles[2], zeros[0], zeros[1], gain, k.spectral_radius_XY,
          k.a4_dia.message.c_str());
    }
  }
}

/// Runs the plate rig's simulator from its equilibrium under `law` (active) for `ticks`, with
/// every gap reference at `reference_m(t)`; returns the gaps seen.
std::vector<double> fly_plate(core::PlantModel& plant, double ts, core::Controller& law, int ticks,
                              const std::function<double(double)>& reference_m,
                              double* peak_abs_voltage = nullptr) {
  std::array<double, core::kMaxChannels> applied{}, next{};
  std::vector<double> gap0;
  core::PlantSignals s;
  for (int k = 0; k < ticks; ++k) {
    plant.measure(s);
    s.seq = static_cast<std::uint64_t>(k);
    for (int c = 0; c < 4; ++c) {
      s.reference_m[static_cast<std::size_t>(c)] = reference_m(s.t_s);
      s.applied_voltage_v[static_cast<std::size_t>(c)] = applied[static_cast<std::size_t>(c)];
    }
    gap0.push_back(s.gap_m[0]);
    law.track(s);
    law.step(s, next);
    plant.advance(applied, ts);
    applied = next;
    if (peak_abs_voltage != nullptr) {
      for (int c = 0; c < 4; ++c) {
        *peak_abs_voltage =
            std::max(*peak_abs_voltage, std::abs(next[static_cast<std::size_t>(c)]));
      }
    }
  }
  return gap0;
}

TEST(HinfDiaControllerType, HinfDiaHoldsPlateOneAndTracksAStepOnTheSimulator) {
  const Loaded l = load(controller_file("plate_hinf_dia.yaml"));
  std::unique_ptr<core::PlantModel> plant = make_plant(l.rig);
  auto& plate = dynamic_cast<core::MagnetPlatePlant&>(*plant);
  const double gap = plate.parameters().operating_gap_m;
  plate.reset_to_equilibrium(gap);
  const double step_m = 0.2e-3;
  double peak_v = 0.0;
  const std::vector<double> g = fly_plate(
      *plant, l.rig.sample_period_s, *l.law, 30000,
      [&](double t) { return t < 0.5 ? gap : gap + step_m; }, &peak_v);
  // Held at equilibrium for 0.5 s, then the step: final value, overshoot, 2 % settling.
  EXPECT_NEAR(g[4999], gap, 1e-7);
  double peak = 0.0, settle_s = 0.0;
  for (std::size_t k = 5000; k < g.size(); ++k) {
    peak = std::max(peak, g[k] - gap);
    if (std::abs(g[k] - gap - step_m) > 0.02 * step_m) settle_s = (k - 5000) * 1e-4;
  }
  const double final_m = g.back() - gap;
  std::printf(
      "DIA on plate 1 (simulator, %.1f mm step): final %.4f mm, overshoot %.0f %%, 2 %% "
      "settling %.3f s, peak |command| %.1f V\n",
      step_m * 1e3, final_m * 1e3, 100 * (peak - step_m) / step_m, settle_s, peak_v);
  EXPECT_FALSE(plant->is_landed());
  EXPECT_NEAR(final_m, step_m, 0.01 * step_m);
  EXPECT_LT(settle_s, 2.0);
  // Paper 001 §5.2.1 reports a large overshoot; the linear current-input loop gives 121 % for
  // plate 1 (tests/design/test_hinf_dia.cpp). The current loop and the sample delay add a little.
  EXPECT_GT((peak - step_m) / step_m, 0.9);
  EXPECT_LT((peak - step_m) / step_m, 1.6);
}

TEST(HinfDiaControllerType, TheSameControllerHoldsPlateTwo) {
  // Paper 001 §5.2.2: plate 2 (0.937 kg) swapped in under the controller designed for plate 1.
  const Loaded l = load(controller_file("plate_hinf_dia.yaml"));
  const RigConfig plate2 = load_rig(testing::source("config/rigs/plate2.yaml"));
  std::unique_ptr<core::PlantModel> plant = make_plant(plate2);
  auto& plate = dynamic_cast<core::MagnetPlatePlant&>(*plant);
  const double gap = plate.parameters().operating_gap_m;
  plate.reset_to_equilibrium(gap);
  const double step_m = 0.2e-3;
  double peak_v = 0.0;
  const std::vector<double> g = fly_plate(
      *plant, plate2.sample_period_s, *l.law, 30000,
      [&](double t) { return t < 0.5 ? gap : gap + step_m; }, &peak_v);
  double peak = 0.0, settle_s = 0.0;
  for (std::size_t k = 5000; k < g.size(); ++k) {
    peak = std::max(peak, g[k] - gap);
    if (std::abs(g[k] - gap - step_m) > 0.02 * step_m) settle_s = (k - 5000) * 1e-4;
  }
  const double final_m = g.back() - gap;
  std::printf(
      "plate-1 DIA on plate 2 (simulator, %.1f mm step): final %.4f mm, overshoot %.0f %%, "
      "2 %% settling %.3f s, peak |command| %.1f V\n",
      step_m * 1e3, final_m * 1e3, 100 * (peak - step_m) / step_m, settle_s, peak_v);
  EXPECT_FALSE(plant->is_landed());
  // The DIA has no exact integrator (pole −9.78e-3 rad/s): plate 2's extra weight leaves an
  // offset of ΔI/K(0) ≈ 0.1 A / 5.3e4 A/m ≈ 2 µm while that pole is still slow.
  EXPECT_NEAR(final_m, step_m, 0.05 * step_m);
  EXPECT_LT(settle_s, 2.5);
}

TEST(HinfDiaControllerType, HinfDiaTakesOverFromThePlatePidWithoutABump) {
  const Loaded dia = load(controller_file("plate_hinf_dia.yaml"));
  const Loaded pid = load(controller_file("plate_pid.yaml"));
  std::unique_ptr<core::PlantModel> plant = make_plant(dia.rig);
  auto& plate = dynamic_cast<core::MagnetPlatePlant&>(*plant);
  const double reference_gap_m = plate.parameters().operating_gap_m;
  plate.reset_to_equilibrium(reference_gap_m);
  const std::array<double, 4> f{0.1, 0.0, 0.05, 0.0};  // uneven load: the PID works for it
  plant->set_disturbance_force_n(f);
  const Takeover t =
      takeover(*plant, dia.rig.sample_period_s, *pid.law, *dia.law, 5000, reference_gap_m);
  std::printf(
      "plate: DIA's first command after 0.5 s in the PID's shadow differs by %.3e V; "
      "largest command step around the switch %.3e V\n",
      t.first_output_error_v, t.largest_step_v);
  EXPECT_LT(t.first_output_error_v, 1e-2);
  EXPECT_FALSE(plant->is_landed());
}

TEST(HinfDiaControllerType, TheTenKilohertzPathAllocatesNothing) {
  const Loaded l = load(controller_file("plate_hinf_dia.yaml"));
  std::unique_ptr<core::PlantModel> plant = make_plant(l.rig);
  auto& plate = dynamic_cast<core::MagnetPlatePlant&>(*plant);
  const double gap = plate.parameters().operating_gap_m;
  plate.reset_to_equilibrium(gap);
  std::array<double, core::kMaxChannels> applied{}, next{};
  core::PlantSignals s;
  {
    maglev::testing::LimitMalloc guard;
    for (int k = 0; k < 2000; ++k) {
      plant->measure(s);
      s.seq = static_cast<std::uint64_t>(k);
      for (std::size_t c = 0; c < 4; ++c) {
        s.reference_m[c] = gap;
        s.applied_voltage_v[c] = applied[c];
      }
      l.law->track(s);
      l.law->step(s, next);
      plant->advance(applied, l.rig.sample_period_s);
      applied = next;
    }
  }
  EXPECT_FALSE(plant->is_landed());
}

TEST(HinfDiaControllerType, PerChannelWeightsGivePerChannelDesigns) {
  // One list entry per magnet: magnet 4 weighs its gap twice as much, the others share eq. 21.
  const Variant v("plate_hinf_dia.yaml", "position_weight_per_m: 1.0e-2",
                  "position_weight_per_m: [1.0e-2, 1.0e-2, 1.0e-2, 2.0e-2]");
  const Loaded l = load(v.path());
  const std::vector<HinfDiaChannel> channels = design_hinf_dia(l.config, l.rig);
  ASSERT_EQ(channels.size(), 4u);
  for (std::size_t c = 1; c < 3; ++c) {
    EXPECT_EQ(channels[c].result.Ak, channels[0].result.Ak) << c;
  }
  EXPECT_DOUBLE_EQ(channels[3].plant.C1(0, 0), 2.0e-2);
  // A heavier position weight asks for a stiffer loop: a larger DC gain K(0) = −Ck·Ak⁻¹·Bk.
  auto dc_gain = [](const core::design::HinfResult& k) {
    return std::abs((k.Dk - k.Ck * k.Ak.partialPivLu().solve(k.Bk))(0, 0));
  };
  std::printf("per-channel: K(0) = %.4g A/m (magnets 1-3), %.4g A/m (magnet 4, theta1 x 2)\n",
              dc_gain(channels[0].result), dc_gain(channels[3].result));
  EXPECT_GT(dc_gain(channels[3].result), 1.2 * dc_gain(channels[0].result));
  for (const Complex p : channels[3].result.closed_loop_poles) EXPECT_LT(p.real(), 0.0) << p;
  EXPECT_EQ(l.law->channel_count(), 4);
}

TEST(HinfDiaControllerType, BadHinfDiaFilesAreRejectedWithTheFailedCondition) {
  {
    // Below γ_opt ≈ 0.059 no central controller exists; the message names the condition.
    const Variant v("plate_hinf_dia.yaml", "gamma: 1.0 ", "gamma: 0.05");
    expect_error(v.path(), v.line(), "design.gamma", "no H-infinity controller at gamma = 0.05");
    try {
      load(v.path());
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_TRUE(what.find("(A1)") != std::string::npos ||
                  what.find("(A2)") != std::string::npos || what.find("(A3)") != std::string::npos)
          << what;
    }
  }
  {
    // (A4) with a larger initial-state weight than the paper's fails and is named.
    const Variant v("plate_hinf_dia.yaml", "dia_weight_n: 1.013e-2", "dia_weight_n: 10");
    expect_error(v.path(), v.line(), "design.dia_weight_n", "(A4) fails");
  }
  {
    const Variant v("plate_hinf_dia.yaml", "noise_weight_m: 0.5", "noise_weight_m: [0.5, 0.5]");
    expect_error(v.path(), v.line(), "design.noise_weight_m",
                 "has 2 entries, the rig has 4 channels");
  }
  {
    const Variant v("plate_hinf_dia.yaml", "discretise: zoh", "discretise: euler");
    expect_error(v.path(), v.line(), "design.discretise", "expected zoh or tustin");
  }
  {
    const Variant v("plate_hinf_dia.yaml", "../rigs/plate1.yaml", "../rigs/ball.yaml");
    expect_error(v.path(), v.line(), "rig", "'magnet_plate' rig");
  }
}

TEST(HinfDiaControllerType, HinfDiaByBisectionDesignsAboveTheOptimum) {
  const Variant v("plate_hinf_dia.yaml", "gamma: 1.0 ",
                  "gamma: {low: 1.0e-3, high: 10, rel_tol: 1.0e-3, factor: 1.5}");
  const Loaded l = load(v.path());
  const std::vector<HinfDiaChannel> channels = design_hinf_dia(l.config, l.rig);
  const double gamma = channels[0].result.gamma;
  std::printf(
      "hinf_dia by bisection: gamma = %.4f = 1.5 x gamma_opt %.4f (design README: ~0.059)\n", gamma,
      gamma / 1.5);
  EXPECT_NEAR(gamma / 1.5, 0.059, 0.003);
  for (const Complex p : channels[0].result.closed_loop_poles) EXPECT_LT(p.real(), 0.0);
}

}  // namespace
}  // namespace maglev::config
