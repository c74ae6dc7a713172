#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <span>

#include "core/flexible_plate/plate_grid.h"

namespace maglev::core::layout {

/// Deflection and support reactions of one load case on the plate held at point units.
struct SupportedSolution {
  Eigen::VectorXd deflection_m;  ///< per node, positive downward; zero (bilinearly) at the units
  Eigen::VectorXd reaction_n;    ///< per unit, upward force on the plate
};

/// The reference the superposed objective is checked against: one sparse solve of the whole
/// saddle-point system of the free plate with bilinear point constraints,
///   [K   B] [w]   [f]
///   [Bᵀ  0] [r] = [0],
/// K the free operator (singular), B the units' stencils. It shares nothing with FreePlateGreen's
/// anchors or UnitSupports' small system (only the grid, K and the stencil weights), so agreement
/// checks the superposition, the rigid-mode handling and the reactions at once. It assembles and
/// factors an (N+m)-square sparse LU per call (tens of ms): what every evaluation of a layout
/// search would cost without superposition. Throws std::invalid_argument if the system is
/// singular (fewer than three non-collinear units).
SupportedSolution solve_supported_direct(const flexible_plate::PlateGrid& grid,
                                         const Eigen::SparseMatrix<double>& stiffness,
                                         std::span<const flexible_plate::PlanePoint> units_m,
                                         const Eigen::VectorXd& nodal_force_n);

}  // namespace maglev::core::layout
