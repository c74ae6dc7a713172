#pragma once

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <span>
#include <vector>

#include "core/flexible_plate/plate_grid.h"

namespace maglev::core::flexible_plate {

/// Deflection and support reactions of one load case.
struct StaticSolution {
  Eigen::VectorXd deflection_m;  ///< per node, positive downward; exactly 0 at the supports
  Eigen::VectorXd reaction_n;    ///< per support, upward force of the support on the plate
};

/// Statics of the plate on point supports at grid nodes (the electromagnet units, which the
/// paper models as simple supports holding the plate at the controlled gap). Supports are exact
/// constraints w = 0, not stiff springs: the supported degrees of freedom are eliminated, so no
/// penalty constant pollutes the conditioning or the reactions. The reduced stiffness K_ff is
/// symmetric positive definite once three non-collinear supports remove the rigid modes; it is
/// factored once (SimplicialLDLT, AMD ordering) in the constructor and every solve reuses the
/// factor, which is what the magnet-layout optimiser needs (deflection is a superposition of
/// unit-load responses). Reactions come from the full operator, r_s = f_s − (K·w)_s; since
/// 1ᵀK = 0 they balance the applied load to rounding.
class PlateStatics {
 public:
  PlateStatics(const PlateGrid& grid, std::span<const PlanePoint> supports);

  const PlateGrid& grid() const { return grid_; }
  const Eigen::SparseMatrix<double>& stiffness() const { return stiffness_; }
  int support_count() const { return static_cast<int>(support_nodes_.size()); }
  const std::vector<int>& support_nodes() const { return support_nodes_; }
  /// Free (unsupported) node of each reduced index, and reduced index of each node (−1 if fixed).
  const std::vector<int>& free_nodes() const { return free_nodes_; }
  const std::vector<int>& reduced_index() const { return reduced_index_; }
  /// Wall time of the one factorisation [s] (for reports; not a test quantity).
  double factorization_time_s() const { return factorization_time_s_; }

  /// Deflection and reactions for nodal forces [N] (positive downward).
  StaticSolution solve(const Eigen::VectorXd& nodal_force_n) const;
  /// Same for several load cases at once, one per column: deflections per column.
  Eigen::MatrixXd solve_deflections(const Eigen::MatrixXd& nodal_force_n) const;
  /// Deflection under 1 N downward at a node (superposition basis for layout search).
  Eigen::VectorXd unit_load_deflection(int node) const;
  /// K_ff⁻¹·rhs on the reduced (free) unknowns, for solvers built on the factor.
  Eigen::MatrixXd solve_reduced(const Eigen::MatrixXd& rhs_free) const;

 private:
  PlateGrid grid_;
  Eigen::SparseMatrix<double> stiffness_;
  std::vector<int> support_nodes_;
  std::vector<int> free_nodes_;
  std::vector<int> reduced_index_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> factor_;
  double factorization_time_s_ = 0.0;
};

}  // namespace maglev::core::flexible_plate
