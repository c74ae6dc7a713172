// Modes of the supported plate and their grid convergence.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <numbers>

#include "core/flexible_plate/plate_modes.h"

namespace maglev::core::flexible_plate {
namespace {

PlateModes modes_at(double spacing_m, int count) {
  PlateParameters p;
  p.grid_spacing_m = spacing_m;
  const PlateGrid grid(p);
  const PlateStatics statics(grid, kPaper003UnitPositions);
  const auto start = std::chrono::steady_clock::now();
  PlateModes m = supported_plate_modes(statics, count);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%.0f mm grid: %d sweeps, %.0f ms; f = ", 1e3 * spacing_m, m.iterations, 1e3 * s);
  for (int k = 0; k < m.frequency_hz.size(); ++k) std::printf("%.4f ", m.frequency_hz[k]);
  std::printf("Hz\n");
  return m;
}

TEST(PlateModes, FirstThreeConvergeWithTheGrid) {
  const PlateModes coarse = modes_at(0.01, 3);
  const PlateModes fine = modes_at(0.005, 3);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(coarse.frequency_hz[k], 0.1);
    EXPECT_LT(std::abs(fine.frequency_hz[k] - coarse.frequency_hz[k]) / fine.frequency_hz[k], 0.02)
        << "mode " << k;
  }
}

TEST(PlateModes, ShapesAreMassOrthonormalEigenvectors) {
  const PlateGrid grid;
  const PlateStatics statics(grid, kPaper003UnitPositions);
  const PlateModes m = supported_plate_modes(statics, 6);
  const Eigen::VectorXd mass = grid.parameters().areal_mass_kg_m2() * grid.nodal_area_m2();
  const Eigen::MatrixXd gram = m.shape.transpose() * mass.asDiagonal() * m.shape;
  EXPECT_LT((gram - Eigen::MatrixXd::Identity(6, 6)).cwiseAbs().maxCoeff(), 1e-9);
  for (int k = 0; k < 6; ++k) {
    const double omega2 = std::pow(2.0 * std::numbers::pi * m.frequency_hz[k], 2);
    Eigen::VectorXd r =
        statics.stiffness() * m.shape.col(k) - omega2 * mass.cwiseProduct(m.shape.col(k));
    for (int s : statics.support_nodes()) r[s] = 0.0;  // reactions live there
    EXPECT_LT(r.norm() / (omega2 * mass.cwiseProduct(m.shape.col(k)).norm()), 1e-4) << k;
  }
}

}  // namespace
}  // namespace maglev::core::flexible_plate
