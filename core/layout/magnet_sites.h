#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/flexible_plate/plate_grid.h"
#include "core/layout/layout_constraints.h"

namespace maglev::core::layout {

/// The candidate magnet centres: a square lattice of LayoutConstraints::magnet_pitch_m, centred on
/// the plate, as many columns and rows as fit with every magnet wholly on the plate (40 mm on the
/// 800×600 mm plate: 20×15 = 300 sites at 20, 60, …, 780 mm and 20, …, 580 mm, all on grid
/// nodes). A layout is a subset of sites, so magnets never overlap (pitch ≥ magnet side is
/// required) and the GA's genes are one bit per site, numbered a + b·columns. The nearest like
/// magnet of a site (paper Fig. 4's interaction factor) is found by scanning lattice rings
/// outward until no farther ring can be closer: exact (integer offsets), and O(1) for dense
/// layouts.
class MagnetSites {
 public:
  /// Throws std::invalid_argument if the pitch is smaller than the magnet (magnets would overlap).
  MagnetSites(const flexible_plate::PlateParameters& plate, const LayoutConstraints& constraints);

  int count() const { return columns_ * rows_; }
  int columns() const { return columns_; }
  int rows() const { return rows_; }
  const flexible_plate::PlanePoint& position(int site) const { return positions_[site]; }
  const std::vector<flexible_plate::PlanePoint>& positions() const { return positions_; }
  /// Site whose centre is within 1 µm of p, or −1.
  int site_at(const flexible_plate::PlanePoint& p) const;

  /// Squared lattice offset Δa² + Δb² from site to the nearest other site with on[s] != 0, or −1
  /// if there is none. Integer arithmetic: exact, so the interaction factor of a site is a table
  /// lookup (LayoutSearchSpace) rather than a hypot and an exp per magnet and evaluation.
  int nearest_on_offset2(int site, std::span<const std::uint8_t> on) const;
  /// pitch·√(nearest_on_offset2) [m], infinity if there is none.
  double nearest_on_distance_m(int site, std::span<const std::uint8_t> on) const;
  double pitch_m() const { return pitch_m_; }
  /// The largest squared offset two sites can have.
  int max_offset2() const { return (columns_ - 1) * (columns_ - 1) + (rows_ - 1) * (rows_ - 1); }

 private:
  int columns_ = 0;
  int rows_ = 0;
  double pitch_m_ = 0.0;
  std::vector<flexible_plate::PlanePoint> positions_;
};

}  // namespace maglev::core::layout
