// Statics on the five units: reaction balance, symmetry, factor-once reuse, magnet law.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdio>

#include "core/flexible_plate/permanent_magnet.h"
#include "core/flexible_plate/plate_statics.h"

namespace maglev::core::flexible_plate {
namespace {

TEST(PlateStatics, ReactionsBalanceTheWeight) {
  const PlateGrid grid;
  const PlateStatics statics(grid, kPaper003UnitPositions);
  const auto start = std::chrono::steady_clock::now();
  const StaticSolution sol = statics.solve(grid.self_weight_load_n());
  const double solve_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double weight = grid.parameters().weight_n();
  const double rel = std::abs(sol.reaction_n.sum() - weight) / weight;
  std::printf(
      "10 mm grid: factor %.1f ms, solve %.2f ms; reactions sum %.6f N (weight %.6f N, "
      "rel err %.1e); max sag %.3f mm\n",
      1e3 * statics.factorization_time_s(), 1e3 * solve_s, sol.reaction_n.sum(), weight, rel,
      1e3 * sol.deflection_m.maxCoeff());
  EXPECT_NEAR(weight, 8.862, 5e-4);
  EXPECT_LT(rel, 1e-9);
  for (int s = 0; s < 5; ++s) EXPECT_EQ(sol.deflection_m[statics.support_nodes()[s]], 0.0);
  // The four outer units carry equal shares (the layout is doubly symmetric).
  for (int s = 2; s < 5; ++s) EXPECT_NEAR(sol.reaction_n[s], sol.reaction_n[1], 1e-9);
}

TEST(PlateStatics, FineGridAndPointForcesBalance) {
  PlateParameters p;
  p.grid_spacing_m = 0.005;
  const PlateGrid grid(p);
  const PlateStatics statics(grid, kPaper003UnitPositions);
  Eigen::VectorXd f = grid.self_weight_load_n();
  grid.add_point_force({0.321, 0.077}, -0.6, f);
  const StaticSolution sol = statics.solve(f);
  std::printf("5 mm grid: %d nodes, factor %.1f ms\n", grid.node_count(),
              1e3 * statics.factorization_time_s());
  EXPECT_LT(std::abs(sol.reaction_n.sum() - (p.weight_n() - 0.6)) / p.weight_n(), 1e-9);
}

TEST(PlateStatics, SymmetricLoadGivesSymmetricDeflection) {
  const PlateGrid grid;
  const PlateStatics statics(grid, kPaper003UnitPositions);
  Eigen::VectorXd f = grid.self_weight_load_n();
  // Four magnets mirrored about both centre lines.
  for (const PlanePoint q : {PlanePoint{0.27, 0.21}, PlanePoint{0.53, 0.21}, PlanePoint{0.27, 0.39},
                             PlanePoint{0.53, 0.39}}) {
    grid.add_point_force(q, -0.4, f);
  }
  const Eigen::VectorXd w = statics.solve(f).deflection_m;
  double worst = 0.0;
  for (int j = 0; j < grid.ny(); ++j) {
    for (int i = 0; i < grid.nx(); ++i) {
      const double a = w[grid.node(i, j)];
      worst = std::max(worst, std::abs(a - w[grid.node(grid.nx() - 1 - i, j)]));
      worst = std::max(worst, std::abs(a - w[grid.node(i, grid.ny() - 1 - j)]));
    }
  }
  EXPECT_LT(worst, 1e-10 * w.cwiseAbs().maxCoeff());
}

TEST(PlateStatics, FactorOnceMatchesFreshSolveAndSuperposes) {
  const PlateGrid grid;
  const PlateStatics reused(grid, kPaper003UnitPositions);
  const std::array<PlanePoint, 3> magnets{{{0.05, 0.05}, {0.40, 0.58}, {0.78, 0.30}}};
  const PermanentMagnetLaw law;
  const double gap_m = 0.05;
  Eigen::VectorXd unused = reused.solve(grid.self_weight_load_n()).deflection_m;  // earlier use
  const Eigen::VectorXd f =
      grid.self_weight_load_n() + permanent_magnet_load_n(grid, law, magnets, gap_m);
  const StaticSolution a = reused.solve(f);
  const StaticSolution b = PlateStatics(grid, kPaper003UnitPositions).solve(f);
  EXPECT_EQ((a.deflection_m - b.deflection_m).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((a.reaction_n - b.reaction_n).cwiseAbs().maxCoeff(), 0.0);
  // Superposition of precomputed unit-load responses, as the layout optimiser will use it.
  Eigen::VectorXd sup = unused;
  const Eigen::VectorXd pm = f - grid.self_weight_load_n();
  for (int n = 0; n < grid.node_count(); ++n) {
    if (pm[n] != 0.0) sup += pm[n] * reused.unit_load_deflection(n);
  }
  EXPECT_LT((sup - a.deflection_m).cwiseAbs().maxCoeff(), 1e-12 * a.deflection_m.norm());
}

TEST(PermanentMagnetLaw, MagnitudesAndInteraction) {
  const PermanentMagnetLaw law;
  std::printf("PM force: 5 mm %.3f N, 40 mm %.4f N, 80 mm %.4f N\n", law.force_n(0.005),
              law.force_n(0.04), law.force_n(0.08));
  EXPECT_GT(law.force_n(0.005), 0.5);
  EXPECT_LT(law.force_n(0.005), 1.0);
  EXPECT_GT(law.force_n(0.04), law.force_n(0.08));
  EXPECT_DOUBLE_EQ(law.interaction_factor(std::numeric_limits<double>::infinity()), 1.0);
  EXPECT_GT(law.interaction_factor(0.03), law.interaction_factor(0.1));
  const PlateGrid grid;
  const std::array<PlanePoint, 2> pair{{{0.30, 0.30}, {0.335, 0.30}}};
  const Eigen::VectorXd f = permanent_magnet_load_n(grid, law, pair, 0.05);
  EXPECT_NEAR(f.sum(), -2.0 * law.force_n(0.05) * law.interaction_factor(0.035), 1e-15);
}

}  // namespace
}  // namespace maglev::core::flexible_plate
