#pragma once

#include <Eigen/Dense>
#include <span>
#include <vector>

#include "core/flexible_plate/plate_grid.h"
#include "core/layout/deflection_cost.h"
#include "core/layout/free_plate_green.h"

namespace maglev::core::layout {

/// The free plate held at its electromagnet units, as paper 003 models levitation: each unit is a
/// point support at its controlled gap (zero deflection there, read bilinearly at the unit's
/// position) that carries whatever upward force the statics need; the plate itself is free, so the
/// units also fix its rigid motion. With v = G·f the free response of FreePlateGreen, the solution
/// is w = v − G·B·r + R·α, where B holds the units' bilinear stencils (the same weights spread a
/// reaction onto the grid and read the deflection at the unit) and r (m reactions) and α (3 rigid
/// amplitudes) solve the small system
///   [BᵀGB  −BᵀR] [r]   [Bᵀv]
///   [RᵀB     0 ] [α] = [Rᵀf]
/// (m constraints Bᵀw = 0; force and moment balance Rᵀ(f − B·r) = 0, so Σr is the load's total).
/// It is nonsingular exactly when the units are not collinear (BᵀR has rank 3) and distinct. The
/// columns G·b_j are built from tabulated Green's columns when the supports are set (an AXPY per
/// stencil node, not a factorisation; a node without a tabulated column costs one solve on the
/// existing factor), so setting the supports costs O(m·N) and each solve O(m·N): the whole point
/// of superposition. Not thread-safe while set_units() runs; solve() is const.
class UnitSupports {
 public:
  /// Throws std::invalid_argument when fewer than 3 units are given, a unit is outside the plate,
  /// two coincide or all lie on one line (RMS distance from their best-fit line < 1 µm), and
  /// std::out_of_range when a stencil node's Green's column is not tabulated.
  UnitSupports(const FreePlateGreen& green, std::span<const flexible_plate::PlanePoint> units_m);

  /// Moves the supports to units_m (same rules and errors as the constructor), reusing the
  /// storage: what a search that moves the units calls once per candidate.
  void set_units(std::span<const flexible_plate::PlanePoint> units_m);

  int unit_count() const { return static_cast<int>(stencils_.size()); }
  const std::vector<flexible_plate::BilinearStencil>& stencils() const { return stencils_; }
  const FreePlateGreen& green() const { return *green_; }

  /// Deflection [m] (N) and reactions [N] (m, upward on the plate) for a load whose free response
  /// is free_response_m = G·f and whose resultant is Rᵀf (FreePlateGreen::resultant). Outputs are
  /// resized if needed.
  void solve(const Eigen::VectorXd& free_response_m, const Eigen::Vector3d& load_resultant,
             Eigen::VectorXd& deflection_m, Eigen::VectorXd& reaction_n) const;
  /// solve() and J_Z, J_D of the deflection in the same pass (superpose_and_measure).
  DeflectionMeasures solve_and_measure(const Eigen::VectorXd& free_response_m,
                                       const Eigen::Vector3d& load_resultant,
                                       Eigen::VectorXd& deflection_m,
                                       Eigen::VectorXd& reaction_n) const;

 private:
  /// The unit reactions (into reaction_n) and rigid-mode amplitudes (the tail) that hold the
  /// free response at the supports under the load's resultant: both solves start here.
  Eigen::VectorXd support_solution(const Eigen::VectorXd& free_response_m,
                                   const Eigen::Vector3d& load_resultant,
                                   Eigen::VectorXd& reaction_n) const;

  const FreePlateGreen* green_;
  std::vector<flexible_plate::BilinearStencil> stencils_;
  Eigen::MatrixXd gb_;  // N×m: G·b_j
  Eigen::FullPivLU<Eigen::MatrixXd> lu_;
};

/// The RMS distance [m] of points from their best-fit line (0 for collinear points): the smallest
/// singular value of the centred coordinates over √m. What "non-collinear" means in numbers.
double spread_from_line_m(std::span<const flexible_plate::PlanePoint> points_m);

}  // namespace maglev::core::layout
