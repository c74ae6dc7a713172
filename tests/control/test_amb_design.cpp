// Paper 002's compensator designs: the general constrained pole placement against the paper's
// closed forms (eqs. 60–65, with the seeds-README errata), closed-loop poles of the realised
// state space against the requested ones, the regulation conditions, discretisation.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "core/control/amb_compensators.h"
#include "core/rigid_plants/amb_rotor.h"

namespace maglev::core::control {
namespace {

using Complex = std::complex<double>;
const Complex kJ(0.0, 1.0);

// Largest distance from each wanted pole to its nearest computed one, relative to |pole|, after
// matching one-to-one (greedy; the poles are well separated).
double pole_mismatch(Eigen::VectorXcd got, const std::vector<Complex>& wanted) {
  EXPECT_EQ(static_cast<std::size_t>(got.size()), wanted.size());
  double worst = 0.0;
  std::vector<bool> used(static_cast<std::size_t>(got.size()), false);
  for (const Complex& w : wanted) {
    double best = 1e300;
    std::size_t best_k = 0;
    for (std::size_t k = 0; k < used.size(); ++k) {
      if (!used[k] && std::abs(got[static_cast<Eigen::Index>(k)] - w) < best) {
        best = std::abs(got[static_cast<Eigen::Index>(k)] - w);
        best_k = k;
      }
    }
    used[best_k] = true;
    worst = std::max(worst, best / std::abs(w));
  }
  return worst;
}

std::vector<Complex> with_conjugates(const std::vector<Complex>& poles) {
  std::vector<Complex> all = poles;
  for (const Complex& p : poles) all.push_back(std::conj(p));
  return all;
}

const AmbRotorParameters kRotor{};  // 1 kg, ks 4e4 N/m, ki 40 N/A: a0 = 4e4, b0 = 40
const std::vector<Complex> kFourPoles{{-150, 150}, {-150, -150}, {-300, 0}, {-400, 0}};
const std::vector<Complex> kFivePoles{{-150, 150}, {-150, -150}, {-300, 0}, {-400, 0}, {-500, 0}};

TEST(AmbDesign, ZeroPowerProperMatchesEquations60To63) {
  const AmbDesignModel model = AmbDesignModel::from(kRotor, 0.0);
  const CompensatorDesign d = design_zero_power(model, Properness::kProper, kFourPoles);
  const Polynomial td = polynomial_from_roots(kFourPoles);
  const std::array<double, 4> closed = zero_power_proper_closed_form(
      model.a0, model.b0, {td[0].real(), td[1].real(), td[2].real(), td[3].real()});
  ASSERT_FALSE(d.complex_coefficients);
  ASSERT_EQ(d.g.size(), 3);
  ASSERT_EQ(d.h.size(), 3);
  EXPECT_NEAR(d.g[0].real(), closed[0], 1e-12 * std::abs(closed[0]));  // g0 = −d0/a0
  EXPECT_NEAR(d.g[1].real(), closed[1], 1e-12 * std::abs(closed[1]));  // g1 = d3
  EXPECT_NEAR(std::abs(d.h[0]), 0.0, 1e-12 * std::abs(d.h[1]));        // h = s·h̃: zero power
  EXPECT_NEAR(d.h[1].real(), closed[2], 1e-12 * std::abs(closed[2]));
  EXPECT_NEAR(d.h[2].real(), closed[3], 1e-12 * std::abs(closed[3]));
  // Printed (63) with 1/h0 (= 1/0 here, h has no constant term) has no value; with 1/b0 it does.
  // Seeds README: the minimal zero-power compensator has exactly one unstable pole, g0 < 0.
  EXPECT_LT(d.g[0].real(), 0.0);
  EXPECT_EQ(d.unstable_controller_pole_count, 1);
  EXPECT_LT(pole_mismatch(d.closed_loop_poles, kFourPoles), 1e-9);
}

TEST(AmbDesign, ZeroPowerStrictlyProperMatchesCorrectedEquation65) {
  const AmbDesignModel model = AmbDesignModel::from(kRotor, 0.0);
  const CompensatorDesign d = design_zero_power(model, Properness::kStrictlyProper, kFivePoles);
  const Polynomial td = polynomial_from_roots(kFivePoles);
  const std::array<double, 5> closed = zero_power_strictly_proper_closed_form(
      model.a0, model.b0, {td[0].real(), td[1].real(), td[2].real(), td[3].real(), td[4].real()});
  ASSERT_EQ(d.g.size(), 4);
  ASSERT_EQ(d.h.size(), 3);  // h̃2·s² + h̃1·s: strictly proper against s³
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(d.g[k].real(), closed[static_cast<std::size_t>(k)],
                1e-11 * std::abs(closed[static_cast<std::size_t>(k)]));
  }
  EXPECT_NEAR(d.h[1].real(), closed[3], 1e-11 * std::abs(closed[3]));
  EXPECT_NEAR(d.h[2].real(), closed[4], 1e-11 * std::abs(closed[4]));
  EXPECT_NEAR(std::abs(d.h[0]), 0.0, 1e-12 * std::abs(d.h[1]));
  EXPECT_LT(pole_mismatch(d.closed_loop_poles, kFivePoles), 1e-9);
  // g0 = −d0/a0 < 0 again: the product of g's roots has the sign of −g0 for a cubic, so an odd
  // number of them are in the right half plane.
  EXPECT_LT(d.g[0].real(), 0.0);
  EXPECT_GE(d.unstable_controller_pole_count, 1);
}

TEST(AmbDesign, IntegralProperMatchesItsClosedForm) {
  const AmbDesignModel model = AmbDesignModel::from(kRotor, 0.0);
  const CompensatorDesign d = design_integral(model, Properness::kProper, kFourPoles);
  const Polynomial td = polynomial_from_roots(kFourPoles);
  const std::array<double, 4> closed = integral_proper_closed_form(
      model.a0, model.b0, {td[0].real(), td[1].real(), td[2].real(), td[3].real()});
  EXPECT_NEAR(std::abs(d.g[0]), 0.0, 1e-12 * std::abs(d.g[1]));  // g = s·g̃: an integrator
  EXPECT_NEAR(d.g[1].real(), closed[0], 1e-12 * closed[0]);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(d.h[k].real(), closed[static_cast<std::size_t>(k) + 1],
                1e-12 * std::abs(closed[static_cast<std::size_t>(k) + 1]));
  }
  EXPECT_EQ(d.unstable_controller_pole_count, 0);
}

TEST(AmbDesign, RealisedClosedLoopHasExactlyTheDesignedPoles) {
  AmbRotorParameters rotor;
  AmbRotorPlant plant(rotor);
  for (Properness pr : {Properness::kProper, Properness::kStrictlyProper}) {
    const auto& poles = pr == Properness::kProper ? kFourPoles : kFivePoles;
    for (const CompensatorDesign& d :
         {design_zero_power(AmbDesignModel::from(rotor, 0.0), pr, poles),
          design_integral(AmbDesignModel::from(rotor, 0.0), pr, poles)}) {
      const Eigen::VectorXcd cl = closed_loop_poles(plant.linearize_current_input(), realize(d, 1));
      EXPECT_LT(pole_mismatch(cl, poles), 1e-8);
    }
  }
}

TEST(AmbDesign, UnbalanceConditionsHoldAndTheRealLoopHasThePolesAndTheirConjugates) {
  AmbRotorParameters rotor;
  rotor.dof = 2;
  const double omega = 300.0;
  const AmbDesignModel model = AmbDesignModel::from(rotor, omega);
  AmbRotorPlant plant(rotor);
  const std::vector<Complex> poles{{-150, 150}, {-150, -150}, {-300, 0}, {-400, 0}, {-500, 0}};
  for (RegulatedOutput out :
       {RegulatedOutput::kDisplacement, RegulatedOutput::kCurrent, RegulatedOutput::kForce}) {
    const CompensatorDesign d = design_unbalance(model, omega, out, StaticRegulation::kIntegral,
                                                 Properness::kProper, poles);
    ASSERT_TRUE(d.complex_coefficients);
    const Complex p = kJ * omega;
    const Complex gv = polynomial_value(d.g, p);
    const Complex hv = polynomial_value(d.h, p);
    const double scale = std::abs(polynomial_value(d.g, -p)) + std::abs(model.b0 * hv) +
                         std::abs(polynomial_value(d.h, -p));
    if (out == RegulatedOutput::kDisplacement) {
      EXPECT_LT(std::abs(gv), 1e-12 * scale);
    }
    if (out == RegulatedOutput::kCurrent) {
      EXPECT_LT(std::abs(hv), 1e-12 * scale);
    }
    if (out == RegulatedOutput::kForce) {
      EXPECT_LT(std::abs(model.a0 * gv - model.b0 * hv), 1e-12 * scale * model.a0);
    }
    EXPECT_LT(std::abs(d.g[0]), 1e-12 * std::abs(d.g[1]));  // the integral constraint too
    EXPECT_DOUBLE_EQ(d.disturbance_frequency_rad_s, omega);
    const Eigen::VectorXcd cl = closed_loop_poles(plant.linearize_current_input(), realize(d, 2));
    EXPECT_LT(pole_mismatch(cl, with_conjugates(poles)), 1e-7);
  }
}

TEST(AmbDesign, GyroscopicRotorIsPlacedOnItsOwnModel) {
  AmbRotorParameters rotor;
  rotor.dof = 2;
  rotor.polar_inertia_kg_m2 = 0.003;
  rotor.transverse_inertia_kg_m2 = 0.01;
  rotor.rotor_speed_rad_s = 600.0;
  AmbRotorPlant plant(rotor);
  const AmbDesignModel model = AmbDesignModel::from(rotor, 600.0);
  EXPECT_DOUBLE_EQ(model.gyroscopic_rad_s, 180.0);
  // Even the zero-power law becomes complex: the plant itself is (eq. 18).
  const CompensatorDesign zp = design_zero_power(model, Properness::kProper, kFourPoles);
  EXPECT_TRUE(zp.complex_coefficients);
  EXPECT_LT(pole_mismatch(closed_loop_poles(plant.linearize_current_input(), realize(zp, 2)),
                          with_conjugates(kFourPoles)),
            1e-8);
  // The same law on the non-spinning model is off: the gyroscopic term matters.
  const CompensatorDesign still =
      design_zero_power(AmbDesignModel::from(rotor, 0.0), Properness::kProper, kFourPoles);
  EXPECT_GT(pole_mismatch(closed_loop_poles(plant.linearize_current_input(), realize(still, 2)),
                          with_conjugates(kFourPoles)),
            1e-2);
}

TEST(AmbDesign, TustinKeepsTheInternalModelExact) {
  const double omega = 300.0;
  const double ts = 1e-4;
  AmbRotorParameters rotor;
  rotor.dof = 2;
  const CompensatorDesign d =
      design_unbalance(AmbDesignModel::from(rotor, omega), omega, RegulatedOutput::kDisplacement,
                       StaticRegulation::kIntegral, Properness::kProper, kFivePoles);
  const design::DiscreteStateSpace k = discretize(d, 2, ts);
  const Eigen::VectorXcd z = Eigen::EigenSolver<Eigen::MatrixXd>(k.Ad, false).eigenvalues();
  auto nearest = [&](Complex target) {
    double best = 1e9;
    for (Eigen::Index i = 0; i < z.size(); ++i) best = std::min(best, std::abs(z[i] - target));
    return best;
  };
  EXPECT_LT(nearest(1.0), 1e-9);
  EXPECT_LT(nearest(std::exp(kJ * omega * ts)), 1e-9);
  EXPECT_LT(nearest(std::exp(-kJ * omega * ts)), 1e-9);
}

TEST(AmbDesign, RejectsImpossibleRequests) {
  const AmbDesignModel model = AmbDesignModel::from(kRotor, 0.0);
  EXPECT_THROW(
      place_compensator(model, {{0.0, RegulatedOutput::kForce}}, Properness::kProper, kFourPoles),
      std::invalid_argument);  // eq. (2): f/w_step → 0 is impossible
  EXPECT_THROW(design_zero_power(model, Properness::kProper, kFivePoles), std::invalid_argument);
  // A complex law cannot be realised on one axis.
  const CompensatorDesign d =
      design_unbalance(model, 300.0, RegulatedOutput::kDisplacement, StaticRegulation::kNone,
                       Properness::kProper, kFourPoles);
  EXPECT_THROW(realize(d, 1), std::invalid_argument);
  // Current regulation at a plant pole (s = ±√a0) has no solution: h(p) = 0 there makes the
  // loop polynomial vanish at p whatever g is.
  EXPECT_THROW(place_compensator(model, {{200.0, RegulatedOutput::kCurrent}}, Properness::kProper,
                                 kFourPoles),
               std::domain_error);
}

}  // namespace
}  // namespace maglev::core::control
