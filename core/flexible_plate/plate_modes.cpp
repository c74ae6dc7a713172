#include "core/flexible_plate/plate_modes.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace maglev::core::flexible_plate {

PlateModes supported_plate_modes(const PlateStatics& statics, int mode_count, double tolerance,
                                 int max_iterations) {
  const int nf = static_cast<int>(statics.free_nodes().size());
  if (mode_count < 1 || mode_count + 8 > nf) {
    throw std::invalid_argument("supported_plate_modes: mode_count out of range");
  }
  const PlateGrid& grid = statics.grid();
  const double rho_h = grid.parameters().areal_mass_kg_m2();
  Eigen::VectorXd mass(nf);
  for (int r = 0; r < nf; ++r) mass[r] = rho_h * grid.nodal_area_m2()[statics.free_nodes()[r]];

  // Smooth, deterministic start vectors: products of low cosines over the plate.
  const int p = mode_count + 8;
  Eigen::MatrixXd x(nf, p);
  const double lx = grid.parameters().length_x_m;
  const double ly = grid.parameters().width_y_m;
  for (int c = 0; c < p; ++c) {
    const int a = c % 4;
    const int b = c / 4;
    for (int r = 0; r < nf; ++r) {
      const int node = statics.free_nodes()[r];
      x(r, c) = std::cos(std::numbers::pi * a * grid.x_m(node) / lx) *
                    std::cos(std::numbers::pi * b * grid.y_m(node) / ly) +
                1e-3 * std::sin(1.0 + 7.0 * c + 0.37 * r);
    }
  }
  Eigen::VectorXd previous = Eigen::VectorXd::Constant(mode_count, -1.0);
  Eigen::VectorXd lambda;
  Eigen::MatrixXd v;
  for (int it = 1; it <= max_iterations; ++it) {
    const Eigen::MatrixXd mx = mass.asDiagonal() * x;
    const Eigen::MatrixXd y = statics.solve_reduced(mx);
    const Eigen::MatrixXd kr = y.transpose() * mx;  // YᵀKY, since K·Y = M·X
    const Eigen::MatrixXd mr = y.transpose() * mass.asDiagonal() * y;
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (kr + kr.transpose()),
                                                                  0.5 * (mr + mr.transpose()));
    lambda = eig.eigenvalues();
    v = eig.eigenvectors();
    x = y * v;  // M-orthonormal Ritz vectors, ascending
    const Eigen::VectorXd wanted = lambda.head(mode_count);
    const double change =
        ((wanted - previous).array().abs() / wanted.array().abs().max(1e-300)).maxCoeff();
    previous = wanted;
    if (it > 1 && change < tolerance) {
      PlateModes out;
      out.iterations = it;
      out.frequency_hz = wanted.array().max(0.0).sqrt() / (2.0 * std::numbers::pi);
      out.shape = Eigen::MatrixXd::Zero(grid.node_count(), mode_count);
      for (int r = 0; r < nf; ++r) {
        out.shape.row(statics.free_nodes()[r]) = x.row(r).head(mode_count);
      }
      return out;
    }
  }
  throw std::runtime_error("supported_plate_modes: subspace iteration did not converge");
}

}  // namespace maglev::core::flexible_plate
