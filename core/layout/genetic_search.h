#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "core/layout/deflection_cost.h"
#include "core/layout/layout_objective.h"
#include "core/layout/layout_search_space.h"

namespace maglev::core::layout {

/// Paper 003's GA (§3.1, Fig. 5) as printed: 32 individuals whose magnet count and places are
/// random at first; each generation keeps the best two unconditionally (elitist preservation),
/// fills the rest with pairs of children of parents chosen by their evaluation, crossed by
/// uniform crossover with probability 0.9 and mutated at 1 % per gene; 300 generations.
/// The paper does not name its selection: this is fitness-proportional (roulette) selection on
/// 1/J, the classic choice with elitism (Goldberg's simple GA), and infeasible individuals have
/// fitness 0. The paper stops when the best J has not changed for 300 generations; that rule is
/// `stall_generations` (0 = always run `generations`, the fixed budget).
struct GeneticSettings {
  int population = 32;
  int generations = 300;
  int elite_count = 2;
  double crossover_rate = 0.9;
  double mutation_rate = 0.01;
  int stall_generations = 0;

  /// Throws std::invalid_argument naming the field out of range.
  void validate() const;
};

/// One GA run: the weighting, the magnets' gap and the seed words of its random stream (the
/// study uses {seed, weighting, gap, run}: every run has its own stream).
struct SearchRequest {
  Weighting weighting;
  double magnet_gap_m = 0.05;
  std::vector<std::uint32_t> seed{1};
  GeneticSettings settings;
};

/// The best individual of a run and how the run went.
struct SearchResult {
  LayoutGenome best_genome;
  Layout best_layout;
  DeflectionMeasures measures;
  Eigen::VectorXd reaction_n;
  double cost = 0.0;
  bool feasible = false;
  /// Best J after the initial population ([0]) and after each generation (non-increasing).
  std::vector<double> best_cost_per_generation;
  long evaluations = 0;    ///< objective evaluations (elites are carried, not re-evaluated)
  long columns_added = 0;  ///< site columns superposed over all evaluations
  long from_scratch = 0;   ///< evaluations not built on a parent's field
  int generations_run = 0;
};

/// Runs the GA on space. Deterministic: the same request gives the same result bit for bit, on
/// any thread. `on_generation(g)` is called after generation g (1-based) if given. Throws
/// std::invalid_argument for an invalid weighting, settings or gap, and std::runtime_error when no
/// unit layout obeying the rules can be drawn.
SearchResult run_layout_search(const LayoutSearchSpace& space, const SearchRequest& request,
                               const std::function<void(int generation)>& on_generation = {});

}  // namespace maglev::core::layout
