#include "core/layout/direct_supported_solve.h"

#include <Eigen/SparseLU>
#include <stdexcept>
#include <vector>

namespace maglev::core::layout {

namespace fp = flexible_plate;

SupportedSolution solve_supported_direct(const fp::PlateGrid& grid,
                                         const Eigen::SparseMatrix<double>& stiffness,
                                         std::span<const fp::PlanePoint> units_m,
                                         const Eigen::VectorXd& nodal_force_n) {
  const int n = grid.node_count();
  const int m = static_cast<int>(units_m.size());
  if (stiffness.rows() != n || nodal_force_n.size() != n) {
    throw std::invalid_argument("solve_supported_direct: sizes do not match the grid");
  }
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(stiffness.nonZeros()) + 8 * m);
  for (int col = 0; col < stiffness.outerSize(); ++col) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(stiffness, col); it; ++it) {
      triplets.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
    }
  }
  for (int j = 0; j < m; ++j) {
    const fp::BilinearStencil s = grid.stencil(units_m[j]);
    for (int k = 0; k < 4; ++k) {
      if (s.weight[k] == 0.0) continue;
      triplets.emplace_back(s.node[k], n + j, s.weight[k]);
      triplets.emplace_back(n + j, s.node[k], s.weight[k]);
    }
  }
  Eigen::SparseMatrix<double> kkt(n + m, n + m);
  kkt.setFromTriplets(triplets.begin(), triplets.end());
  kkt.makeCompressed();
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(kkt);
  if (lu.info() != Eigen::Success) {
    throw std::invalid_argument(
        "solve_supported_direct: singular system (units collinear or too few)");
  }
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + m);
  rhs.head(n) = nodal_force_n;
  const Eigen::VectorXd x = lu.solve(rhs);
  if (lu.info() != Eigen::Success || !x.allFinite()) {
    throw std::invalid_argument("solve_supported_direct: the solve failed");
  }
  SupportedSolution out;
  out.deflection_m = x.head(n);
  out.reaction_n = x.tail(m);
  return out;
}

}  // namespace maglev::core::layout
