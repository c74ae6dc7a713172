// The plate operator: material constants of the seeds README, symmetry, the rigid-mode null space
// of the free plate and the biharmonic stencil in the interior.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/flexible_plate/plate_grid.h"
#include "core/flexible_plate/plate_stiffness.h"

namespace maglev::core::flexible_plate {
namespace {

TEST(PlateParameters, SeedsReadmeValues) {
  const PlateParameters p;
  EXPECT_NEAR(p.flexural_rigidity_n_m(), 0.2608, 5e-5);
  EXPECT_NEAR(p.self_weight_pressure_n_m2(), 18.46, 5e-3);
  EXPECT_NEAR(p.weight_n(), 8.862, 5e-4);
  const PlateGrid grid(p);
  EXPECT_EQ(grid.nx(), 81);
  EXPECT_EQ(grid.ny(), 61);
  EXPECT_EQ(grid.node_count(), 4941);
  EXPECT_NEAR(grid.nodal_area_m2().sum(), 0.48, 1e-14);
}

TEST(PlateParameters, RejectsSpacingThatDoesNotDivide) {
  PlateParameters p;
  p.grid_spacing_m = 0.007;
  EXPECT_THROW(PlateGrid{p}, std::invalid_argument);
}

TEST(PlateStiffness, SymmetricWithRigidNullSpace) {
  const PlateGrid grid;
  const Eigen::SparseMatrix<double> k = assemble_plate_stiffness(grid);
  const Eigen::SparseMatrix<double> asym = k - Eigen::SparseMatrix<double>(k.transpose());
  EXPECT_EQ(asym.norm(), 0.0);
  Eigen::VectorXd one = Eigen::VectorXd::Ones(grid.node_count());
  Eigen::VectorXd x(grid.node_count()), y(grid.node_count());
  for (int n = 0; n < grid.node_count(); ++n) {
    x[n] = grid.x_m(n);
    y[n] = grid.y_m(n);
  }
  // Scale: K applied to a unit-amplitude field of curvature 1/L² gives forces of ~D·s²/L².
  const double scale = k.norm();
  EXPECT_LT((k * one).norm() / scale, 1e-13);
  EXPECT_LT((k * x).norm() / scale, 1e-13);
  EXPECT_LT((k * y).norm() / scale, 1e-13);
}

TEST(PlateStiffness, NullSpaceIsExactlyThreeDimensional) {
  // Dense spectrum on a coarse grid (100 mm: 9×7 = 63 nodes), relative to the largest eigenvalue.
  PlateParameters p;
  p.grid_spacing_m = 0.1;
  const PlateGrid grid(p);
  const Eigen::MatrixXd k = Eigen::MatrixXd(assemble_plate_stiffness(grid));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(k);
  const Eigen::VectorXd ev = eig.eigenvalues() / eig.eigenvalues().maxCoeff();
  std::printf("free plate, 100 mm grid: smallest relative eigenvalues %.2e %.2e %.2e | %.2e\n",
              ev[0], ev[1], ev[2], ev[3]);
  EXPECT_GT(ev[0], -1e-14);  // positive semi-definite
  EXPECT_LT(std::abs(ev[2]), 1e-14);
  EXPECT_GT(ev[3], 1e-5);
}

TEST(PlateStiffness, InteriorIsTheBiharmonicStencil) {
  // K·w / A_n = D∇⁴w exactly for quartic fields at nodes two away from every edge.
  const PlateGrid grid;
  const Eigen::SparseMatrix<double> k = assemble_plate_stiffness(grid);
  const double d = grid.parameters().flexural_rigidity_n_m();
  Eigen::VectorXd w(grid.node_count());
  for (int n = 0; n < grid.node_count(); ++n) {
    const double x = grid.x_m(n), y = grid.y_m(n);
    w[n] = x * x * x * x + 3.0 * x * x * y * y + 2.0 * y * y * y * y;  // ∇⁴w = 24 + 24 + 48
  }
  const Eigen::VectorXd f = k * w;
  const int probe = grid.node(40, 30);
  EXPECT_NEAR(f[probe] / grid.nodal_area_m2()[probe], 96.0 * d, 1e-6 * 96.0 * d);
}

}  // namespace
}  // namespace maglev::core::flexible_plate
