// The decentralised PID that the plate rigs' fallback controller (config/controllers/
// plate_pid.yaml) uses, checked here on the plant itself: one gap loop per magnet on the voltage
// drive, e = gap − reference, u = bias + kp·e + ki·∫e + kd·ẏ (dirty derivative of the gap,
// τ = 1/3000 s), Ts = 100 µs with one sample of delay. The same gains must hold both plates
// (paper 001 §5.2 swaps the plate under one controller).
//
// Why these gains: per magnet the voltage-driven plant is −b/((s² − ω²)(s + R/L)), and with a PID
// the four dominant closed-loop poles always sum to −R/L = −45.9 rad/s, so they cannot all be
// fast. kd must exceed ω²/b and kp must lie in (R/L·ω²/b, R/L·kd) for every mode of both plates
// (heave b, ω²; pitch/roll 0.75·b, 0.75·ω²; plate 2 b × 0.76): kp = 900 V/m, kd = 30 V·s/m,
// ki = 4000 V/(m·s) maximise the slowest decay rate over those four cases (8.5 rad/s, by a grid
// search on the linear loop). The price of the pole-sum limit is light damping (ζ ≈ 0.11 at
// 75 rad/s) and 45–65 % overshoot on a 1 mm step ramped at the rigs' 4 mm/s. Larger kp and kd
// cut the overshoot but leave a nearly undamped pole pair near 110 rad/s.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>

#include "core/derivative_filter.h"
#include "core/rigid_plants/magnet_plate_plant.h"

namespace maglev::core {
namespace {

constexpr double kTs_s = 1e-4;
constexpr double kGap_m = 5e-3;
constexpr double kSupport_m = 8e-3;
constexpr double kKp_v_per_m = 900.0;
constexpr double kKi_v_per_m_s = 4000.0;
constexpr double kKd_v_s_per_m = 30.0;
constexpr double kTau_s = 1.0 / 3000.0;
constexpr double kBias_v = 3.0687;  // R·I of plate 1 at 5 mm; plate 2's integrator adds 0.98 V

/// The tiny inline PID: four independent loops, output clamped to ±30 V (the rigs' limits).
class PlatePid {
 public:
  std::array<double, 4> step(const PlantSignals& s, const std::array<double, 4>& reference_m) {
    std::array<double, 4> u{};
    for (int c = 0; c < 4; ++c) {
      const double e = s.gap_m[c] - reference_m[c];
      const double v = filter_[c].update(s.gap_m[c]);
      u[c] =
          std::clamp(kBias_v + kKp_v_per_m * e + integral_v_[c] + kKd_v_s_per_m * v, -30.0, 30.0);
      integral_v_[c] += kTs_s * kKi_v_per_m_s * e;
    }
    return u;
  }

 private:
  std::array<DerivativeFilter, 4> filter_{
      DerivativeFilter(kTau_s, kTs_s), DerivativeFilter(kTau_s, kTs_s),
      DerivativeFilter(kTau_s, kTs_s), DerivativeFilter(kTau_s, kTs_s)};
  std::array<double, 4> integral_v_{};
};

struct Extremes {
  double min_gap_m = 1.0;
  double max_gap_m = 0.0;
  bool touched_face = false;
};

/// Runs the loop for duration_s: the answer to sample k is applied over tick k+1.
template <typename Reference>
Extremes run(MagnetPlatePlant& plant, PlatePid& pid, std::array<double, 4>& applied,
             double duration_s, Reference reference) {
  Extremes x;
  PlantSignals s;
  const int ticks = static_cast<int>(std::lround(duration_s / kTs_s));
  for (int k = 0; k < ticks; ++k) {
    plant.measure(s);
    const std::array<double, 4> command = pid.step(s, reference(s.t_s));
    plant.advance(applied, kTs_s);
    applied = command;
    for (int c = 0; c < 4; ++c) {
      x.min_gap_m = std::min(x.min_gap_m, s.gap_m[c]);
      x.max_gap_m = std::max(x.max_gap_m, s.gap_m[c]);
    }
    x.touched_face = x.touched_face || plant.is_at_magnet_face();
  }
  return x;
}

/// Reference: a 4 mm/s ramp from the support to the operating gap (the rigs' default rate).
std::array<double, 4> lift(double t_s) {
  const double r = std::max(kGap_m, kSupport_m - 0.004 * t_s);
  return {r, r, r, r};
}

// The continuous closed loop on the 4-channel voltage model (PID with its derivative filter):
// stable for both plates, every mode decaying at ≥ 7 rad/s, except one pole at 0. The four gaps of
// a rigid plate satisfy g0 − g1 + g2 − g3 ≡ 0, so the integrators' twist combination integrates
// zero forever; the twist current pattern it drives exerts no force or moment, so the plate never
// feels it. (On a rig, gap sensors whose offsets are not coplanar feed that integrator a constant
// and it winds up slowly: a limit of decentralised PI on a 4-point rigid plate.)
TEST(MagnetPlatePid, LinearClosedLoopIsStableForBothPlates) {
  for (const MagnetPlateParameters& p :
       {MagnetPlateParameters::plate1(), MagnetPlateParameters::plate2()}) {
    const LinearModel g = MagnetPlatePlant(p).linearize(kGap_m);
    // States [x (10), w (4): ∫e, ξ (4): filter], ξ̇ = (y − ξ)/τ, ẏ ≈ (y − ξ)/τ, r = 0.
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(18, 18);
    const Eigen::MatrixXd kd_over_tau = Eigen::MatrixXd::Identity(4, 4) * (kKd_v_s_per_m / kTau_s);
    const Eigen::MatrixXd u_x = (kKp_v_per_m * Eigen::MatrixXd::Identity(4, 4) + kd_over_tau) * g.C;
    a.block(0, 0, 10, 10) = g.A + g.B * u_x;
    a.block(0, 10, 10, 4) = g.B * kKi_v_per_m_s;
    a.block(0, 14, 10, 4) = -g.B * kd_over_tau;
    a.block(10, 0, 4, 10) = g.C;
    a.block(14, 0, 4, 10) = g.C / kTau_s;
    a.block(14, 14, 4, 4) = -Eigen::MatrixXd::Identity(4, 4) / kTau_s;
    const Eigen::EigenSolver<Eigen::MatrixXd> eig(a);
    const Eigen::Vector4d twist = Eigen::Vector4d(1, -1, 1, -1) / 2.0;
    double slowest = -1e9;
    int zero_poles = 0;
    for (Eigen::Index j = 0; j < a.rows(); ++j) {
      const std::complex<double> pole = eig.eigenvalues()[j];
      if (std::abs(pole) < 1e-6) {
        ++zero_poles;
        const Eigen::Vector4d w = eig.eigenvectors().col(j).segment<4>(10).real();
        EXPECT_NEAR(std::abs(w.normalized().dot(twist)), 1.0, 1e-9) << "the twist integrator";
        continue;
      }
      slowest = std::max(slowest, pole.real());
    }
    EXPECT_EQ(zero_poles, 1);
    EXPECT_LT(slowest, -7.0) << "mass " << p.mass_kg << "\n" << eig.eigenvalues();
  }
}

TEST(MagnetPlatePid, LiftsBothPlatesFromTheSupportsAndHoldsTheOperatingGap) {
  for (const MagnetPlateParameters& p :
       {MagnetPlateParameters::plate1(), MagnetPlateParameters::plate2()}) {
    MagnetPlatePlant plant(p);
    plant.reset_to_rest();
    PlatePid pid;
    std::array<double, 4> applied{};
    const Extremes x = run(plant, pid, applied, 3.0, lift);
    EXPECT_FALSE(x.touched_face) << p.mass_kg;
    EXPECT_GT(x.min_gap_m, 3.5e-3) << p.mass_kg;  // the lift overshoots by < 1.5 mm
    EXPECT_FALSE(plant.is_landed()) << p.mass_kg;
    const MagnetPlatePlant::MagnetVector gaps = plant.magnet_gaps_m(plant.state());
    const MagnetPlatePlant::MagnetVector currents = plant.state().tail<4>();
    for (int c = 0; c < 4; ++c) {
      EXPECT_NEAR(gaps[c], kGap_m, 2e-6) << p.mass_kg << " channel " << c;
      EXPECT_NEAR(currents[c], p.per_magnet_equilibrium_current_a(kGap_m), 1e-3);
    }
    EXPECT_LT(plant.state().segment<5>(1).norm(), 1e-5);  // level and still
  }
}

// Paper 001 §5.2: a 1 mm reference step, on both plates with the same controller, ramped at the
// rigs' reference rate (4 mm/s) as the supervisor applies it.
TEST(MagnetPlatePid, FollowsAOneMillimetreStepOnBothPlates) {
  for (const MagnetPlateParameters& p :
       {MagnetPlateParameters::plate1(), MagnetPlateParameters::plate2()}) {
    MagnetPlatePlant plant(p);
    plant.reset_to_rest();
    PlatePid pid;
    std::array<double, 4> applied{};
    run(plant, pid, applied, 3.0, lift);
    const double t0_s = plant.time_s();
    const Extremes x = run(plant, pid, applied, 2.5, [t0_s](double t_s) {
      const double r = std::min(6e-3, kGap_m + 0.004 * (t_s - t0_s));
      return std::array<double, 4>{r, r, r, r};
    });
    EXPECT_FALSE(plant.is_landed());
    EXPECT_GT(x.max_gap_m, 6e-3 + 0.2e-3) << p.mass_kg;  // lightly damped, as expected
    EXPECT_LT(x.max_gap_m, 6e-3 + 0.8e-3) << p.mass_kg;  // but clear of the support (8 mm)
    const MagnetPlatePlant::MagnetVector gaps = plant.magnet_gaps_m(plant.state());
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(gaps[c], 6e-3, 5e-6) << p.mass_kg << " " << c;
  }
}

// A 0.3 N load at one corner: the integrators return every gap to the reference, with the
// loaded magnet carrying more current and the opposite one less.
TEST(MagnetPlatePid, IntegralActionRejectsACornerLoad) {
  MagnetPlatePlant plant(MagnetPlateParameters::plate1());
  plant.reset_to_rest();
  PlatePid pid;
  std::array<double, 4> applied{};
  run(plant, pid, applied, 3.0, lift);
  const std::array<double, 4> load{0.3, 0.0, 0.0, 0.0};
  plant.set_disturbance_force_n(load);
  const Extremes x = run(plant, pid, applied, 3.0, lift);
  EXPECT_FALSE(plant.is_landed());
  EXPECT_LT(x.max_gap_m, 6e-3);
  const MagnetPlatePlant::MagnetVector gaps = plant.magnet_gaps_m(plant.state());
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(gaps[c], kGap_m, 5e-6) << c;
  const MagnetPlatePlant::MagnetVector currents = plant.state().tail<4>();
  const double i_eq = plant.parameters().per_magnet_equilibrium_current_a(kGap_m);
  EXPECT_GT(currents[0], i_eq + 0.01);
  EXPECT_LT(currents[2], i_eq);
}

}  // namespace
}  // namespace maglev::core
