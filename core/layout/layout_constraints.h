#pragma once

#include <span>
#include <string>

#include "core/flexible_plate/plate_grid.h"

namespace maglev::core::layout {

/// The geometric and physical rules a magnet layout must obey, with the sizes they need. Paper
/// 003 gives the magnet (30×30×15 mm) and the plate; the unit's footprint, the margins and the
/// magnet site pitch are ASSUMED (README.md): a unit is an 80×80 mm square (two U-core
/// electromagnets and a gap sensor), units and magnets are axis-aligned squares that may touch but
/// not overlap, every footprint lies on the plate with `edge_margin_m` to spare, and the magnets
/// sit on a lattice of `magnet_pitch_m` centred on the plate (40 mm: 20×15 = 300 sites on the
/// 800×600 mm plate). Units must be well away from collinear (RMS distance from their best-fit line
/// ≥ `min_spread_m`): on a line the free plate turns about it and the deflection is unbounded.
/// Units only pull, so each must carry at least `min_unit_force_n` of the plate (a layout whose
/// magnets lift the plate off a unit is infeasible, however flat).
struct LayoutConstraints {
  int unit_count = 5;
  double unit_half_width_m = 0.04;     ///< half the unit footprint's side [m] (assumed)
  double magnet_half_width_m = 0.015;  ///< half the magnet's side [m] (paper: 30 mm)
  double edge_margin_m = 0.01;         ///< footprint to plate edge, at least [m] (assumed)
  double magnet_pitch_m = 0.04;        ///< lattice of candidate magnet centres [m] (assumed)
  double min_spread_m = 0.02;          ///< units' RMS distance from their best-fit line [m]
  double min_unit_force_n = 0.1;       ///< least upward pull each unit must supply [N]

  /// Throws std::invalid_argument when a value is out of range or the rules admit no layout on
  /// this plate: the units' footprints do not fit between the margins, unit_count of them cannot
  /// be placed without overlap and off a line with min_spread_m, no magnet fits on the plate, or
  /// the units together must carry more than the plate weighs. Each message names the rule and
  /// its numbers.
  void validate(const flexible_plate::PlateParameters& plate) const;

  /// Why the units break the rules (inside with margins, no overlap, spread), or "" if they do
  /// not. Does not check the forces (that needs the statics).
  std::string unit_violation(const flexible_plate::PlateParameters& plate,
                             std::span<const flexible_plate::PlanePoint> units_m) const;
  /// True when a magnet centred at magnet_m overlaps the footprint of a unit centred at unit_m.
  bool magnet_blocked_by_unit(const flexible_plate::PlanePoint& magnet_m,
                              const flexible_plate::PlanePoint& unit_m) const;
};

}  // namespace maglev::core::layout
