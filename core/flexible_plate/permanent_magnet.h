#pragma once

#include <Eigen/Dense>
#include <span>

#include "core/flexible_plate/plate_grid.h"

namespace maglev::core::flexible_plate {

/// Attractive force of one permanent magnet (paper 003: 30×30×15 mm, 0.12 T surface flux density)
/// on the 0.24 mm sheet versus the gap g between magnet face and sheet, and the increase of that
/// force when another magnet of the same polarity is near (paper Figs. 2 and 4, which are not in
/// the text). ASSUMED values, to be replaced by measurements or the paper's FEM data:
/// F(g) = F0/(1 + g/g0)^n with n = 4, the far-field decay of a dipole over its image in an iron
/// sheet, g0 = 30 mm (the magnet size, where the near-field flattens), and F0 = 1.5 N, of the order
/// of B²·S/(2μ0) = 5.2 N at contact reduced for the saturating thin sheet; this gives 0.81 N at
/// 5 mm and 0.05 N … 0.008 N over the paper's 40 … 80 mm search range. Interaction: the force is
/// multiplied by 1 + a·exp(−d/d0) for the nearest neighbour at centre distance d (a = 0.3,
/// d0 = 40 mm; paper: the force grows as like magnets approach). Deflection does not feed back
/// into the gap (the gap changes by mm while it is tens of mm), as in the paper's analysis.
struct PermanentMagnetLaw {
  double contact_force_n = 1.5;        ///< F0
  double decay_length_m = 0.03;        ///< g0
  double exponent = 4.0;               ///< n
  double interaction_gain = 0.3;       ///< a
  double interaction_length_m = 0.04;  ///< d0

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
  /// F(g) [N], attractive (toward the magnet), for gap_m >= 0.
  double force_n(double gap_m) const;
  /// 1 + a·exp(−d/d0) for the nearest like magnet at distance_m (1 when there is none).
  double interaction_factor(double nearest_distance_m) const;
};

/// Nodal forces [N] (positive downward, so the upward pull is negative) of magnets above the plate
/// at positions_m, all at gap_m, each scaled by the interaction factor of its nearest neighbour and
/// shared bilinearly between the nodes of its cell.
Eigen::VectorXd permanent_magnet_load_n(const PlateGrid& grid, const PermanentMagnetLaw& law,
                                        std::span<const PlanePoint> positions_m, double gap_m);

}  // namespace maglev::core::flexible_plate
