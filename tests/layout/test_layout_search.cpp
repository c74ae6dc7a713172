// The GA's fast path on the superposed objective: incremental equals fresh equals direct, the
// GA is reproducible bit for bit, its layouts obey the rules, and bad input is refused clearly.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "core/layout/direct_supported_solve.h"
#include "core/layout/genetic_search.h"
#include "core/layout/random_stream.h"

namespace maglev::core::layout {
namespace {

namespace fp = flexible_plate;

const std::vector<fp::PlanePoint> kReferenceUnits(fp::kPaper003UnitPositions.begin(),
                                                  fp::kPaper003UnitPositions.end());

const LayoutSearchSpace& magnet_space() {
  static const fp::PlateGrid grid;
  static const LayoutSearchSpace space(grid, {}, kReferenceUnits, {}, SearchVariables::kMagnets);
  return space;
}

LayoutGenome random_magnets(const LayoutSearchSpace& space, std::uint32_t seed, double density) {
  const std::uint32_t words[] = {seed};
  RandomStream random(words);
  LayoutGenome g = space.reference_genome();
  for (auto& bit : g.magnet_on) bit = random.uniform() < density;
  return g;
}

double relative_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

TEST(LayoutSearchSpace, SitesAndTheReferenceLayout) {
  const LayoutSearchSpace& space = magnet_space();
  EXPECT_EQ(space.sites().count(), 300);
  EXPECT_EQ(space.sites().columns(), 20);
  EXPECT_NEAR(space.sites().position(0).x_m, 0.02, 1e-12);
  EXPECT_NEAR(space.sites().position(299).y_m, 0.58, 1e-12);
  // A 30 mm magnet may not overlap an 80 mm unit: centres closer than 55 mm in both x and y are
  // blocked, 3 x 2 sites around each outer unit and 2 x 3 around the centre one.
  EXPECT_EQ(space.open_sites().size(), 300u - 5u * 6u);
  LayoutState state;
  const Weighting even{0.5, 0.5};
  space.evaluate(space.reference_genome(), 0.05, even, {}, state);
  EXPECT_DOUBLE_EQ(state.cost, 1.0);
  EXPECT_TRUE(state.feasible);
}

TEST(LayoutSearchSpace, NearestMagnetByRingsEqualsThePairwiseSearch) {
  const LayoutSearchSpace& space = magnet_space();
  const MagnetSites& sites = space.sites();
  for (const double density : {0.01, 0.05, 0.5}) {
    const LayoutGenome g = random_magnets(space, 3, density);
    for (int s = 0; s < sites.count(); ++s) {
      double pairwise = std::numeric_limits<double>::infinity();
      int offset2 = -1;
      for (int t = 0; t < sites.count(); ++t) {
        if (t == s || !g.magnet_on[t]) continue;
        const int da = t % sites.columns() - s % sites.columns();
        const int db = t / sites.columns() - s / sites.columns();
        if (offset2 < 0 || da * da + db * db < offset2) offset2 = da * da + db * db;
        pairwise = std::min(pairwise, std::hypot(sites.position(t).x_m - sites.position(s).x_m,
                                                 sites.position(t).y_m - sites.position(s).y_m));
      }
      EXPECT_EQ(sites.nearest_on_offset2(s, g.magnet_on), offset2) << s;
      if (offset2 < 0) {
        EXPECT_TRUE(std::isinf(sites.nearest_on_distance_m(s, g.magnet_on)));
      } else {
        EXPECT_NEAR(sites.nearest_on_distance_m(s, g.magnet_on), pairwise, 1e-15) << s;
      }
    }
  }
}

// The fast path with fixed units (no solve per evaluation), from scratch and from a parent,
// against the general objective and the direct sparse solve of the whole plate.
TEST(LayoutSearchSpace, SuperposedAndIncrementalMatchTheDirectSolve) {
  const LayoutSearchSpace& space = magnet_space();
  const fp::PlateGrid& grid = space.objective().grid();
  const Weighting weighting{0.3, 0.7};
  LayoutState parent;
  space.evaluate(random_magnets(space, 11, 0.4), 0.045, weighting, {}, parent);
  for (std::uint32_t seed = 20; seed < 24; ++seed) {
    const LayoutGenome g = random_magnets(space, seed, 0.1 + 0.2 * (seed - 20));
    LayoutState fresh, incremental;
    const EvaluationTrace t0 = space.evaluate(g, 0.045, weighting, {}, fresh);
    const LayoutState* parents[] = {&parent};
    const EvaluationTrace t1 = space.evaluate(g, 0.045, weighting, parents, incremental);
    EXPECT_EQ(t0.base, -1);
    const Layout layout = space.decode(g, 0.045);
    Eigen::VectorXd f = grid.self_weight_load_n();
    f += fp::permanent_magnet_load_n(grid, space.objective().law(), layout.magnets_m, 0.045);
    const SupportedSolution direct =
        solve_supported_direct(grid, space.objective().green().stiffness(), layout.units_m, f);
    const LayoutEvaluation general = space.objective().evaluate(layout);
    std::printf(
        "%zu magnets (incremental from parent: %d columns vs %d): J = %.6f, rel diff to direct "
        "%.1e (fresh) %.1e (incremental), reactions %.1e\n",
        layout.magnets_m.size(), t1.columns_added, t0.columns_added, fresh.cost,
        relative_difference(fresh.field_m, direct.deflection_m),
        relative_difference(incremental.field_m, direct.deflection_m),
        relative_difference(fresh.reaction_n, direct.reaction_n));
    EXPECT_LT(relative_difference(fresh.field_m, direct.deflection_m), 1e-9);
    EXPECT_LT(relative_difference(incremental.field_m, direct.deflection_m), 1e-9);
    EXPECT_LT(relative_difference(fresh.reaction_n, direct.reaction_n), 1e-9);
    EXPECT_LT(relative_difference(incremental.field_m, fresh.field_m), 1e-12);
    EXPECT_NEAR(incremental.cost, fresh.cost, 1e-12);
    EXPECT_NEAR(general.measures.mean_abs_m, fresh.measures.mean_abs_m,
                1e-10 * fresh.measures.mean_abs_m);
    // Reactions and magnets together carry the weight.
    EXPECT_NEAR(fresh.reaction_n.sum() + general.magnet_force_n, grid.parameters().weight_n(),
                1e-9);
  }
}

SearchRequest quick_request(std::uint32_t seed, int generations) {
  SearchRequest request;
  request.weighting = {0.5, 0.5};
  request.magnet_gap_m = 0.06;
  request.seed = {seed, 4, 5};
  request.settings.generations = generations;
  return request;
}

TEST(GeneticSearch, SameSeedSameRunBitForBitAndOtherSeedsDiffer) {
  const LayoutSearchSpace& space = magnet_space();
  const SearchResult a = run_layout_search(space, quick_request(1, 40));
  const SearchResult b = run_layout_search(space, quick_request(1, 40));
  const SearchResult c = run_layout_search(space, quick_request(2, 40));
  EXPECT_EQ(a.best_genome, b.best_genome);
  EXPECT_EQ(a.best_cost_per_generation, b.best_cost_per_generation);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_NE(a.best_cost_per_generation, c.best_cost_per_generation);
  EXPECT_EQ(a.evaluations, 32 + 40 * 30);
}

TEST(GeneticSearch, ImprovesOnTheReferenceAndObeysTheRules) {
  const LayoutSearchSpace& space = magnet_space();
  const SearchResult r = run_layout_search(space, quick_request(3, 300));
  std::printf(
      "300 generations: J = %.4f (J_Z/J_Z0 %.3f, J_D/J_D0 %.3f), %zu magnets, %ld "
      "evaluations, %.1f columns each, %ld from scratch\n",
      r.cost, r.measures.mean_abs_m / space.reference().mean_abs_m,
      r.measures.max_abs_m / space.reference().max_abs_m, r.best_layout.magnets_m.size(),
      r.evaluations, double(r.columns_added) / r.evaluations, r.from_scratch);
  ASSERT_TRUE(r.feasible);
  EXPECT_LT(r.cost, 0.9);
  for (std::size_t g = 1; g < r.best_cost_per_generation.size(); ++g) {
    EXPECT_LE(r.best_cost_per_generation[g], r.best_cost_per_generation[g - 1]);
  }
  EXPECT_EQ(r.best_cost_per_generation.back(), r.cost);
  EXPECT_GE(r.reaction_n.minCoeff(), space.constraints().min_unit_force_n);
  for (const fp::PlanePoint& m : r.best_layout.magnets_m) {
    for (const fp::PlanePoint& u : r.best_layout.units_m) {
      EXPECT_FALSE(space.constraints().magnet_blocked_by_unit(m, u));
    }
  }
  // The best layout re-evaluated on the general path (a fresh solve of its loads).
  const LayoutEvaluation general = space.objective().evaluate(r.best_layout);
  EXPECT_NEAR((Weighting{0.5, 0.5}.cost(general.measures, space.reference())), r.cost, 1e-9);
}

// Moving units tabulates the Green's columns of every node a unit may stand on: a 20 mm grid
// (1271 nodes) keeps that quick; the reference units move to the nearest 20 mm nodes.
TEST(GeneticSearch, MovesTheUnitsWithinTheRules) {
  fp::PlateParameters coarse;
  coarse.grid_spacing_m = 0.02;
  static const fp::PlateGrid grid(coarse);
  const std::vector<fp::PlanePoint> units{
      {0.40, 0.30}, {0.16, 0.12}, {0.64, 0.12}, {0.16, 0.48}, {0.64, 0.48}};
  const LayoutSearchSpace space(grid, {}, units, {}, SearchVariables::kUnits);
  SearchRequest request = quick_request(5, 60);
  request.weighting = {1.0, 0.0};
  const SearchResult r = run_layout_search(space, request);
  std::printf("units only, 60 generations: J_Z/J_Z0 = %.4f at", r.cost);
  for (const auto& u : r.best_layout.units_m)
    std::printf(" (%.0f, %.0f)", 1e3 * u.x_m, 1e3 * u.y_m);
  std::printf(" mm\n");
  ASSERT_TRUE(r.feasible);
  EXPECT_TRUE(r.best_layout.magnets_m.empty());
  EXPECT_EQ(space.constraints().unit_violation(grid.parameters(), r.best_layout.units_m), "");
  Eigen::VectorXd f = grid.self_weight_load_n();
  const SupportedSolution direct =
      solve_supported_direct(grid, space.objective().green().stiffness(), r.best_layout.units_m, f);
  const DeflectionMeasures m = measure_deflection(direct.deflection_m);
  EXPECT_NEAR(m.mean_abs_m / space.reference().mean_abs_m, r.cost, 1e-9);
  EXPECT_NEAR(direct.reaction_n.sum(), grid.parameters().weight_n(), 1e-9);
}

TEST(LayoutBadInput, ZeroWeightsAreRefused) {
  const LayoutSearchSpace& space = magnet_space();
  SearchRequest request = quick_request(1, 1);
  request.weighting = {0.0, 0.0};
  try {
    run_layout_search(space, request);
    FAIL() << "accepted W_Z = W_D = 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("W_Z = W_D = 0"), std::string::npos) << e.what();
  }
  request.weighting = {0.7, 0.7};
  EXPECT_THROW(run_layout_search(space, request), std::invalid_argument);
  request.weighting = {-0.5, 1.5};
  EXPECT_THROW(run_layout_search(space, request), std::invalid_argument);
}

TEST(LayoutBadInput, CollinearUnitsAreRefused) {
  const fp::PlateGrid grid;
  const std::vector<fp::PlanePoint> line{
      {0.1, 0.3}, {0.25, 0.3}, {0.4, 0.3}, {0.55, 0.3}, {0.7, 0.3}};
  try {
    const LayoutObjective objective(grid, {}, line);
    FAIL() << "accepted collinear units";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("collinear"), std::string::npos) << e.what();
  }
  const LayoutConstraints rules;
  EXPECT_NE(rules.unit_violation(grid.parameters(), line).find("collinear"), std::string::npos);
  try {
    const LayoutSearchSpace space(grid, {}, line, rules, SearchVariables::kMagnets);
    FAIL() << "accepted collinear fixed units";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("collinear"), std::string::npos) << e.what();
  }
}

TEST(LayoutBadInput, ImpossibleConstraintsAreRefusedWithTheirNumbers) {
  const fp::PlateParameters plate;
  const auto message = [&](const LayoutConstraints& c) {
    try {
      c.validate(plate);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  LayoutConstraints c;
  c.edge_margin_m = 0.3;
  EXPECT_NE(message(c).find("does not fit on the 800 mm x 600 mm plate"), std::string::npos)
      << message(c);
  c = {};
  c.unit_half_width_m = 0.2;  // 400 mm units: two fit across, one down
  EXPECT_NE(message(c).find("non-overlapping units"), std::string::npos) << message(c);
  c = {};
  c.min_unit_force_n = 2.0;  // 5 x 2 N > 8.86 N
  EXPECT_NE(message(c).find("the plate weighs 8.86"), std::string::npos) << message(c);
  c = {};
  c.min_spread_m = 0.5;
  EXPECT_NE(message(c).find("min_spread_m"), std::string::npos) << message(c);
  c = {};
  c.unit_count = 2;
  EXPECT_NE(message(c).find("cannot hold a free plate"), std::string::npos) << message(c);
  c = {};
  c.magnet_pitch_m = 0.02;  // closer than the 30 mm magnet
  const fp::PlateGrid grid;
  EXPECT_THROW(LayoutSearchSpace(grid, {}, kReferenceUnits, c, SearchVariables::kMagnets),
               std::invalid_argument);
}

}  // namespace
}  // namespace maglev::core::layout
