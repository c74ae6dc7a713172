#include "core/flexible_plate/plate_statics.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "core/flexible_plate/plate_stiffness.h"

namespace maglev::core::flexible_plate {

PlateStatics::PlateStatics(const PlateGrid& grid, std::span<const PlanePoint> supports)
    : grid_(grid), stiffness_(assemble_plate_stiffness(grid)) {
  if (supports.size() < 3) throw std::invalid_argument("PlateStatics: need >= 3 supports");
  const int n = grid_.node_count();
  reduced_index_.assign(n, 0);
  for (const PlanePoint& p : supports) {
    const int node = grid_.node_at(p);
    if (reduced_index_[node] < 0) throw std::invalid_argument("PlateStatics: duplicate support");
    reduced_index_[node] = -1;
    support_nodes_.push_back(node);
  }
  for (int k = 0; k < n; ++k) {
    if (reduced_index_[k] == 0) {
      reduced_index_[k] = static_cast<int>(free_nodes_.size());
      free_nodes_.push_back(k);
    }
  }
  // K_ff: keep the rows and columns of free nodes.
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(stiffness_.nonZeros());
  for (int col = 0; col < stiffness_.outerSize(); ++col) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(stiffness_, col); it; ++it) {
      const int r = reduced_index_[it.row()];
      const int c = reduced_index_[it.col()];
      if (r >= 0 && c >= 0) triplets.emplace_back(r, c, it.value());
    }
  }
  const int nf = static_cast<int>(free_nodes_.size());
  Eigen::SparseMatrix<double> kff(nf, nf);
  kff.setFromTriplets(triplets.begin(), triplets.end());
  const auto start = std::chrono::steady_clock::now();
  factor_.compute(kff);
  factorization_time_s_ =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (factor_.info() != Eigen::Success || (factor_.vectorD().array() <= 0.0).any()) {
    throw std::invalid_argument(
        "PlateStatics: supported stiffness is singular (supports collinear?)");
  }
}

Eigen::MatrixXd PlateStatics::solve_reduced(const Eigen::MatrixXd& rhs_free) const {
  return factor_.solve(rhs_free);
}

Eigen::MatrixXd PlateStatics::solve_deflections(const Eigen::MatrixXd& nodal_force_n) const {
  const int nf = static_cast<int>(free_nodes_.size());
  Eigen::MatrixXd rhs(nf, nodal_force_n.cols());
  for (int r = 0; r < nf; ++r) rhs.row(r) = nodal_force_n.row(free_nodes_[r]);
  const Eigen::MatrixXd wf = factor_.solve(rhs);
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(grid_.node_count(), nodal_force_n.cols());
  for (int r = 0; r < nf; ++r) w.row(free_nodes_[r]) = wf.row(r);
  return w;
}

StaticSolution PlateStatics::solve(const Eigen::VectorXd& nodal_force_n) const {
  if (nodal_force_n.size() != grid_.node_count()) {
    throw std::invalid_argument("PlateStatics::solve: force vector size != node count");
  }
  StaticSolution out;
  out.deflection_m = solve_deflections(nodal_force_n);
  const Eigen::VectorXd internal = stiffness_ * out.deflection_m;
  out.reaction_n.resize(support_count());
  for (int s = 0; s < support_count(); ++s) {
    out.reaction_n[s] = nodal_force_n[support_nodes_[s]] - internal[support_nodes_[s]];
  }
  return out;
}

Eigen::VectorXd PlateStatics::unit_load_deflection(int node) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(grid_.node_count());
  f[node] = 1.0;
  return solve_deflections(f);
}

}  // namespace maglev::core::flexible_plate
