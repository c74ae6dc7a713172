// The superposed layout objective against direct FDM solves: shapes, reactions, J_Z0, J_D0.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "core/layout/direct_supported_solve.h"
#include "core/layout/layout_objective.h"
#include "core/layout/layout_search_space.h"
#include "core/layout/unit_supports.h"

namespace maglev::core::layout {
namespace {

namespace fp = flexible_plate;

const std::vector<fp::PlanePoint> kReferenceUnits(fp::kPaper003UnitPositions.begin(),
                                                  fp::kPaper003UnitPositions.end());

double relative_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

TEST(LayoutObjective, ReferenceLayoutGivesJz0AndJd0AndCarriesTheWeight) {
  const fp::PlateGrid grid;
  const LayoutObjective objective(grid, {}, kReferenceUnits);
  const LayoutEvaluation ref = objective.evaluate({kReferenceUnits, {}, 0.05});
  std::printf("J_Z0 = %.6f mm, J_D0 = %.6f mm, reactions %.6f %.6f %.6f %.6f %.6f N (sum %.6f)\n",
              1e3 * objective.reference().mean_abs_m, 1e3 * objective.reference().max_abs_m,
              ref.reaction_n[0], ref.reaction_n[1], ref.reaction_n[2], ref.reaction_n[3],
              ref.reaction_n[4], ref.reaction_n.sum());
  EXPECT_NEAR(ref.reaction_n.sum(), grid.parameters().weight_n(), 1e-9);
  EXPECT_NEAR(grid.parameters().weight_n(), 8.862, 5e-4);
  // The same plate on the same supports as PlateStatics (exact constraints at nodes).
  const fp::PlateStatics statics(grid, kReferenceUnits);
  const fp::StaticSolution direct = statics.solve(grid.self_weight_load_n());
  EXPECT_LT(relative_difference(ref.deflection_m, direct.deflection_m), 1e-9);
  EXPECT_LT(relative_difference(ref.reaction_n, direct.reaction_n), 1e-9);
  EXPECT_NEAR(objective.reference().max_abs_m, direct.deflection_m.cwiseAbs().maxCoeff(), 1e-12);
}

// Paper 003 §2.2 put the units "where the plate without magnets sags least": the seeds README
// layout is a local minimum of J_Z on the 10 mm grid (no unit moved by one node lowers it), while
// the maximum deflection J_D still drops by moving the centre unit.
TEST(LayoutObjective, TheReferenceUnitsAreALocalMinimumOfTheMeanDeflection) {
  const fp::PlateGrid grid;
  const LayoutObjective objective(grid, {}, kReferenceUnits);
  const Weighting mean_only{1.0, 0.0}, max_only{0.0, 1.0};
  double best_max = 1.0;
  for (int unit = 0; unit < 5; ++unit) {
    for (const auto& [dx, dy] : {std::pair{0.01, 0.0}, {-0.01, 0.0}, {0.0, 0.01}, {0.0, -0.01}}) {
      Layout moved{kReferenceUnits, {}, 0.05};
      moved.units_m[unit].x_m += dx;
      moved.units_m[unit].y_m += dy;
      EXPECT_GT(objective.cost(moved, mean_only), 1.0) << unit << " " << dx << " " << dy;
      best_max = std::min(best_max, objective.cost(moved, max_only));
    }
  }
  EXPECT_LT(best_max, 0.99);
}

TEST(LayoutObjective, RandomOffGridLayoutsMatchTheDirectSolve) {
  const fp::PlateGrid grid;
  const LayoutObjective objective(grid, {}, kReferenceUnits);
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> x(0.06, 0.74), y(0.06, 0.54), px(0.0, 0.8), py(0.0, 0.6);
  for (int trial = 0; trial < 4; ++trial) {
    Layout layout;
    layout.magnet_gap_m = 0.04 + 0.01 * trial;
    while (layout.units_m.size() < 5) layout.units_m.push_back({x(random), y(random)});
    for (int k = 0; k < 20 * trial; ++k) layout.magnets_m.push_back({px(random), py(random)});
    const LayoutEvaluation fast = objective.evaluate(layout);
    Eigen::VectorXd f = grid.self_weight_load_n();
    f += fp::permanent_magnet_load_n(grid, objective.law(), layout.magnets_m, layout.magnet_gap_m);
    const SupportedSolution direct =
        solve_supported_direct(grid, objective.green().stiffness(), layout.units_m, f);
    const double dw = relative_difference(fast.deflection_m, direct.deflection_m);
    const double dr = relative_difference(fast.reaction_n, direct.reaction_n);
    std::printf("trial %d: %zu magnets, max sag %.3f mm, rel diff w %.1e, r %.1e\n", trial,
                layout.magnets_m.size(), 1e3 * fast.measures.max_abs_m, dw, dr);
    EXPECT_LT(dw, 1e-9);
    EXPECT_LT(dr, 1e-9);
    EXPECT_NEAR(fast.reaction_n.sum(), f.sum(), 1e-9 * f.sum());
    // The units hold the plate where they are: zero deflection read bilinearly there.
    for (const fp::PlanePoint& u : layout.units_m) {
      EXPECT_LT(std::abs(grid.stencil(u).read(fast.deflection_m)), 1e-12);
    }
  }
}

}  // namespace
}  // namespace maglev::core::layout
