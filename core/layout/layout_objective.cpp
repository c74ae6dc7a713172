#include "core/layout/layout_objective.h"

#include <cmath>
#include <stdexcept>

#include "core/layout/unit_supports.h"

namespace maglev::core::layout {

namespace fp = flexible_plate;

LayoutObjective::LayoutObjective(const fp::PlateGrid& grid, const fp::PermanentMagnetLaw& law,
                                 std::span<const fp::PlanePoint> reference_units_m,
                                 std::span<const int> tabulated_nodes)
    : green_(grid, tabulated_nodes),
      law_(law),
      reference_units_m_(reference_units_m.begin(), reference_units_m.end()) {
  law_.validate();
  const Eigen::VectorXd gravity = grid.self_weight_load_n();
  gravity_response_m_ = green_.apply(gravity);
  gravity_resultant_ = green_.resultant(gravity);
  reference_ = evaluate(Layout{reference_units_m_, {}, 0.05}).measures;
}

LayoutEvaluation LayoutObjective::evaluate(const Layout& layout) const {
  LayoutEvaluation out;
  Eigen::VectorXd free_response = gravity_response_m_;
  Eigen::Vector3d resultant = gravity_resultant_;
  if (!layout.magnets_m.empty()) {
    if (!(layout.magnet_gap_m > 0.0) || !std::isfinite(layout.magnet_gap_m)) {
      throw std::invalid_argument("LayoutObjective: the magnet gap must be finite and > 0");
    }
    const Eigen::VectorXd magnets =
        fp::permanent_magnet_load_n(grid(), law_, layout.magnets_m, layout.magnet_gap_m);
    free_response += green_.apply(magnets);
    resultant += green_.resultant(magnets);
    out.magnet_force_n = -magnets.sum();
  }
  const UnitSupports supports(green_, layout.units_m);
  supports.solve(free_response, resultant, out.deflection_m, out.reaction_n);
  out.measures = measure_deflection(out.deflection_m);
  return out;
}

double LayoutObjective::cost(const Layout& layout, const Weighting& weighting) const {
  weighting.validate();
  return weighting.cost(evaluate(layout).measures, reference_);
}

}  // namespace maglev::core::layout
