// Closed loop on the modal plant: five decentralised PID gap loops (one per unit, as in paper 003
// §4.2) over an inner current loop lift the plate off its stops and hold it at 5 mm. This checks
// that the reduced model behaves like the rig (collocated, stabilisable unit by unit), and prints
// the cost of one 100 µs tick (a figure, not an assertion; timing goals live in bench/).
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/derivative_filter.h"
#include "core/flexible_plate/flexible_plate_plant.h"
#include "core/flexible_plate/plate_statics.h"

namespace maglev::core::flexible_plate {
namespace {

TEST(PlateLevitation, DecentralisedPidHoldsFiveMillimetres) {
  FlexiblePlatePlant plant;
  const auto& unit = plant.parameters().unit;
  constexpr double kTs = 1e-4;
  // Per-unit design on a fifth of the plate mass at 5 mm (F ≈ 1.77 N, Kx ≈ 690 N/m, Ki ≈ 5.9 N/A):
  // closed-loop poles near −60 ± 60j rad/s plus a slow integrator.
  const double kp = 340.0, kd = 3.6, ki = 2000.0;  // A/m, A·s/m, A/(m·s)
  const double current_feedback = 1500.0 * unit.inductance_h() - unit.coil_resistance_ohm;
  const double i0 =
      std::sqrt(plant.parameters().plate.weight_n() / 5.0 / unit.force_constant_n_m2_per_a2()) *
      (unit.operating_gap_m + unit.gap_offset_m);
  std::array<DerivativeFilter, 5> rate{DerivativeFilter(3e-4, kTs), DerivativeFilter(3e-4, kTs),
                                       DerivativeFilter(3e-4, kTs), DerivativeFilter(3e-4, kTs),
                                       DerivativeFilter(3e-4, kTs)};
  std::array<double, 5> integral{}, command{}, applied{};
  PlantSignals s;
  double sum = 0.0, sum2 = 0.0;
  int count = 0;
  const int ticks = 30000;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < ticks; ++k) {
    plant.measure(s);
    const double t = k * kTs;
    const double reference = t < 1.0 ? 8e-3 - 3e-3 * t : 5e-3;  // ramp off the stops
    for (int c = 0; c < 5; ++c) {
      const double error = s.gap_m[c] - reference;  // too far → more current
      integral[c] += kTs * error;
      const double i_ref =
          std::max(0.0, i0 + kp * error + kd * rate[c].update(s.gap_m[c]) + ki * integral[c]);
      command[c] =
          unit.coil_resistance_ohm * i_ref + current_feedback * (i_ref - s.coil_current_a[c]);
    }
    plant.advance(applied, kTs);
    applied = command;  // one-sample computational delay
    if (t >= 2.0) {
      for (int c = 0; c < 5; ++c) {
        sum += s.gap_m[c];
        sum2 += s.gap_m[c] * s.gap_m[c];
        ++count;
      }
    }
  }
  const double us =
      1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / ticks;
  const double mean = sum / count;
  const double sd = std::sqrt(std::max(0.0, sum2 / count - mean * mean));
  std::printf("levitated: mean gap %.4f mm, sd %.2e mm; %.2f µs per tick (plant + 5 loops)\n",
              1e3 * mean, 1e3 * sd, us);
  EXPECT_FALSE(plant.is_landed());
  for (int c = 0; c < 5; ++c) EXPECT_NEAR(s.gap_m[c], 5e-3, 2e-5) << "unit " << c;
  EXPECT_LT(sd, 1e-5);
  // Held at the units, the levitated plate takes the shape of the FDM plate on five supports.
  const PlateStatics statics(plant.grid(), plant.parameters().unit_positions);
  const Eigen::VectorXd sag = statics.solve(plant.grid().self_weight_load_n()).deflection_m;
  const Eigen::VectorXd shape = plant.position_field_m().array() - 5e-3;
  const double rel = (shape - sag).cwiseAbs().maxCoeff() / sag.cwiseAbs().maxCoeff();
  std::printf("levitated shape vs FDM statics on five supports: %.2e of max sag\n", rel);
  EXPECT_LT(rel, 1e-2);
}

}  // namespace
}  // namespace maglev::core::flexible_plate
