// The modal plant against the FDM statics: rest on the stops, settling under constant currents,
// modal truncation, lift-off, and no allocation on the 10 kHz path.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "core/flexible_plate/flexible_plate_plant.h"
#include "core/flexible_plate/plate_statics.h"
#include "tests/common/limit_malloc.h"

namespace maglev::core::flexible_plate {
namespace {

FlexiblePlatePlantParameters with_magnets() {
  FlexiblePlatePlantParameters p;
  p.permanent_magnets = {{0.05, 0.05}, {0.75, 0.05}, {0.05, 0.55}, {0.75, 0.55}, {0.40, 0.05}};
  p.permanent_magnet_gap_m = 0.01;
  return p;
}

// The FDM reference: the plate on exact supports at the units, under the same distributed load.
StaticSolution reference(const FlexiblePlatePlant& plant) {
  const PlateGrid& grid = plant.grid();
  const PlateStatics statics(grid, plant.parameters().unit_positions);
  const auto& p = plant.parameters();
  return statics.solve(grid.self_weight_load_n() +
                       permanent_magnet_load_n(grid, p.permanent_magnet_law, p.permanent_magnets,
                                               p.permanent_magnet_gap_m));
}

double max_error(const FlexiblePlatePlant& plant, const StaticSolution& ref) {
  const Eigen::VectorXd sag = plant.position_field_m().array() - plant.parameters().landing_gap_m;
  return (sag - ref.deflection_m).cwiseAbs().maxCoeff();
}

TEST(FlexiblePlatePlant, RestsOnTheStopsInStaticBalance) {
  FlexiblePlatePlant plant(with_magnets());
  EXPECT_EQ(plant.channel_count(), 5);
  EXPECT_TRUE(plant.is_landed());
  std::printf("reduced order %d; reduced free-plate frequencies [Hz]:", plant.reduced_order());
  for (int k = 0; k < plant.frequencies_hz().size(); ++k) {
    std::printf(" %.2f", plant.frequencies_hz()[k]);
  }
  std::printf("\n");
  EXPECT_LT(plant.frequencies_hz().head(3).maxCoeff(), 1e-3);  // rigid heave, pitch, roll
  EXPECT_GT(plant.frequencies_hz()[3], 1.0);
  const StaticSolution ref = reference(plant);
  const double sag = ref.deflection_m.cwiseAbs().maxCoeff();
  EXPECT_LT(max_error(plant, ref), 1e-9 * sag);  // static correction: exact statics
  PlantSignals s;
  plant.measure(s);
  for (int c = 0; c < 5; ++c) {
    EXPECT_DOUBLE_EQ(s.gap_m[c], 8e-3);
    EXPECT_NEAR(plant.stop_force_n()[c], ref.reaction_n[c], 1e-9 * ref.reaction_n.sum());
  }
}

TEST(FlexiblePlatePlant, ModalTruncationErrorWithoutStaticCorrection) {
  // Measured: 42 % (6 modes), 8.7 % (12), 1.6 % (24) of the maximum sag; hence the default
  // static-correction vector, which makes the reduced statics exact.
  double previous = 1.0;
  for (int modes : {6, 12, 24}) {
    FlexiblePlatePlantParameters p = with_magnets();
    p.static_correction = false;
    p.mode_count = modes;
    const FlexiblePlatePlant plant(p);
    const StaticSolution ref = reference(plant);
    const double rel = max_error(plant, ref) / ref.deflection_m.cwiseAbs().maxCoeff();
    std::printf("static truncation error with %d modes, no correction: %.2f %% of max sag\n", modes,
                100.0 * rel);
    EXPECT_LT(rel, previous);
    previous = rel;
  }
  EXPECT_LT(previous, 0.03);
}

TEST(FlexiblePlatePlant, ConstantCurrentsSettleToTheStaticSolution) {
  FlexiblePlatePlantParameters p = with_magnets();
  p.modal_damping_ratio = 0.2;  // settle in a few seconds of simulated time
  FlexiblePlatePlant plant(p);
  // Start flat on the stops (undeformed), then hold 0.3 A in every unit (below lift-off).
  Eigen::VectorXd flat = Eigen::VectorXd::Zero(plant.reduced_order());
  flat.head(5).setConstant(p.landing_gap_m);
  const FlexiblePlatePlant::UnitArray current{0.3, 0.3, 0.3, 0.3, 0.3};
  plant.set_state(flat, Eigen::VectorXd::Zero(plant.reduced_order()), current);
  std::array<double, 5> volts;
  volts.fill(0.3 * p.unit.coil_resistance_ohm);
  for (int k = 0; k < 40000; ++k) plant.advance(volts, 1e-4);
  const StaticSolution ref = reference(plant);
  const double sag = ref.deflection_m.cwiseAbs().maxCoeff();
  std::printf("after 4 s: max deviation from FDM statics %.2e of max sag\n",
              max_error(plant, ref) / sag);
  EXPECT_LT(max_error(plant, ref), 1e-5 * sag);
  const auto force = plant.unit_force_n();
  for (int c = 0; c < 5; ++c) {
    EXPECT_NEAR(force[c], p.unit.force_constant_n_m2_per_a2() * std::pow(0.3 / 8.1e-3, 2), 1e-9);
    // Forces at a support change the reactions, not the deflection.
    EXPECT_NEAR(plant.stop_force_n()[c], ref.reaction_n[c] - force[c], 1e-6);
  }
  EXPECT_TRUE(plant.is_landed());
}

TEST(FlexiblePlatePlant, StrongCurrentsLiftThePlateOffItsStops) {
  FlexiblePlatePlant plant;
  std::array<double, 5> volts;
  volts.fill(1.5 * plant.parameters().unit.coil_resistance_ohm);  // 1.5 A, ≈ 4 N per unit
  for (int k = 0; k < 300; ++k) plant.advance(volts, 1e-4);
  PlantSignals s;
  plant.measure(s);
  EXPECT_FALSE(plant.is_landed());
  for (int c = 0; c < 5; ++c) EXPECT_LT(s.gap_m[c], 8e-3);
  for (int c = 0; c < 5; ++c) EXPECT_TRUE(std::isfinite(s.gap_m[c]));
}

TEST(FlexiblePlatePlant, RealTimePathAllocatesNothing) {
  FlexiblePlatePlant plant;
  std::array<double, 5> volts{20.0, 10.0, 10.0, 10.0, 10.0};
  PlantSignals s;
  maglev::testing::LimitMalloc guard;
  for (int k = 0; k < 2000; ++k) {
    plant.advance(volts, 1e-4);
    plant.measure(s);
  }
}

TEST(FlexiblePlatePlant, EquilibriumHoldsAndLinearisationMatchesTheNonlinearModel) {
  FlexiblePlatePlant plant;
  const auto current = plant.equilibrium_current_a(5e-3);
  double total = 0.0;
  for (double i : current)
    total += plant.parameters().unit.force_constant_n_m2_per_a2() * std::pow(i / 5.1e-3, 2);
  EXPECT_NEAR(total, plant.parameters().plate.weight_n(), 1e-9);  // units carry the weight
  const LinearModel lin = plant.linearize(5e-3);
  const Eigen::VectorXcd poles = lin.A.eigenvalues();
  int unstable = 0;
  for (int k = 0; k < poles.size(); ++k) unstable += poles[k].real() > 1e-6 ? 1 : 0;
  std::printf("equilibrium currents at 5 mm: %.4f %.4f %.4f %.4f %.4f A; %d unstable poles\n",
              current[0], current[1], current[2], current[3], current[4], unstable);
  EXPECT_EQ(unstable, 5);  // one magnetic negative spring per unit

  // Small voltage step on unit No. 5 for 20 ms: nonlinear vs linear (RK4 on the same grid).
  plant.reset_to_equilibrium(5e-3);
  std::array<double, 5> volts;
  for (int c = 0; c < 5; ++c) volts[c] = lin.u_op[c];
  volts[4] += 0.01;
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(lin.state_count());
  Eigen::VectorXd du = Eigen::VectorXd::Zero(5);
  du[4] = 0.01;
  const double h = 1e-4;
  for (int k = 0; k < 200; ++k) {
    plant.advance(volts, h);
    const auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      return lin.A * x + lin.B * du;
    };
    const Eigen::VectorXd k1 = f(dx), k2 = f(dx + 0.5 * h * k1), k3 = f(dx + 0.5 * h * k2),
                          k4 = f(dx + h * k3);
    dx += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  PlantSignals s;
  plant.measure(s);
  const Eigen::VectorXd y_lin = lin.C * dx;
  for (int c = 0; c < 5; ++c) {
    const double y_nl = s.gap_m[c] - 5e-3;
    EXPECT_NEAR(y_nl, y_lin[c], 0.01 * y_lin.cwiseAbs().maxCoeff() + 1e-9) << c;
  }
  std::printf("20 ms after +10 mV on unit 5: gap change %.3f µm (linear %.3f µm)\n",
              1e6 * (s.gap_m[4] - 5e-3), 1e6 * y_lin[4]);
}

}  // namespace
}  // namespace maglev::core::flexible_plate
