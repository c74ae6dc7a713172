#pragma once

#include <Eigen/Dense>
#include <span>
#include <vector>

#include "core/flexible_plate/permanent_magnet.h"
#include "core/flexible_plate/plate_grid.h"
#include "core/layout/deflection_cost.h"
#include "core/layout/free_plate_green.h"

namespace maglev::core::layout {

/// A candidate layout of paper 003: where the electromagnet units hold the plate, where the
/// permanent magnets pull on it, and the magnets' gap (face to sheet, the same for all, 40–80 mm in
/// the paper's search).
struct Layout {
  std::vector<flexible_plate::PlanePoint> units_m;
  std::vector<flexible_plate::PlanePoint> magnets_m;
  double magnet_gap_m = 0.05;
};

/// The statics of one layout: the plate's shape under gravity and the magnets, held at the units.
struct LayoutEvaluation {
  Eigen::VectorXd deflection_m;  ///< per node, downward from the units' plane
  Eigen::VectorXd reaction_n;    ///< per unit, the upward pull it must supply
  DeflectionMeasures measures;   ///< J_Z, J_D
  double magnet_force_n = 0.0;   ///< the magnets' total upward pull
};

/// Paper 003's objective for any layout, on the free FDM plate: the deflection under gravity
/// (ρhg on the lumped nodal areas) and the permanent magnets (PermanentMagnetLaw at the layout's
/// gap, each scaled by the interaction factor of its nearest like magnet, spread bilinearly),
/// with the units as point supports (UnitSupports), then J_Z, J_D and J against the reference
/// layout: the units given at construction with no magnets (J_Z0, J_D0; J = 1 there). The plate
/// is factored once here (FreePlateGreen); evaluate() superposes the precomputed gravity response
/// with one back-substitution for the magnets' load and the small support system, so it never
/// factors. It is the general path (any unit and magnet positions, on or off the grid), for
/// references, reports and tests; LayoutSearchSpace is the GA's fast path on the same factor.
/// The units' forces are the support reactions: what the statics need, whatever force law then
/// supplies them (the unit's k·(i/(X + x0))² turns them into currents in the plant).
class LayoutObjective {
 public:
  /// Throws std::invalid_argument for an invalid law or reference units that cannot hold the
  /// plate (fewer than three, outside, coincident or collinear).
  LayoutObjective(const flexible_plate::PlateGrid& grid,
                  const flexible_plate::PermanentMagnetLaw& law,
                  std::span<const flexible_plate::PlanePoint> reference_units_m,
                  std::span<const int> tabulated_nodes = {});

  const flexible_plate::PlateGrid& grid() const { return green_.grid(); }
  const FreePlateGreen& green() const { return green_; }
  const flexible_plate::PermanentMagnetLaw& law() const { return law_; }
  const std::vector<flexible_plate::PlanePoint>& reference_units_m() const {
    return reference_units_m_;
  }
  /// J_Z0, J_D0: the reference units, no magnets.
  const DeflectionMeasures& reference() const { return reference_; }
  /// G·f_gravity and Rᵀf_gravity (the free response and resultant of the self-weight).
  const Eigen::VectorXd& gravity_response_m() const { return gravity_response_m_; }
  const Eigen::Vector3d& gravity_resultant() const { return gravity_resultant_; }

  /// The layout's statics and measures. Throws std::invalid_argument when its units cannot hold
  /// the plate or a magnet is off the plate.
  LayoutEvaluation evaluate(const Layout& layout) const;
  /// J of a layout under a weighting (validated).
  double cost(const Layout& layout, const Weighting& weighting) const;

 private:
  FreePlateGreen green_;
  flexible_plate::PermanentMagnetLaw law_;
  std::vector<flexible_plate::PlanePoint> reference_units_m_;
  Eigen::VectorXd gravity_response_m_;
  Eigen::Vector3d gravity_resultant_;
  DeflectionMeasures reference_;
};

}  // namespace maglev::core::layout
