#include "core/layout/genetic_search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "core/layout/random_stream.h"

namespace maglev::core::layout {

namespace {

struct Individual {
  LayoutGenome genome;
  LayoutState state;
};

// Draws unit nodes until they obey the rules (validated rules admit layouts, but a tight set may
// be rare under uniform draws: give up with a clear error rather than loop for ever).
void draw_units(const LayoutSearchSpace& space, RandomStream& random, LayoutGenome& genome) {
  const std::vector<int>& choices = space.unit_node_choices();
  const int units = space.constraints().unit_count;
  constexpr int kTries = 100000;
  for (int attempt = 0; attempt < kTries; ++attempt) {
    genome.unit_nodes.resize(units);
    for (int& node : genome.unit_nodes) node = choices[random.below(choices.size())];
    if (space.unit_violation(genome).empty()) return;
  }
  throw std::runtime_error("layout search: " + std::to_string(kTries) +
                           " random unit layouts all broke the rules; relax the margins, the "
                           "footprint or min_spread_m");
}

LayoutGenome random_genome(const LayoutSearchSpace& space, RandomStream& random) {
  LayoutGenome genome;
  genome.magnet_on.assign(space.sites().count(), 0);
  if (space.units_move()) draw_units(space, random, genome);
  if (space.magnets_move()) {
    // The paper's initialisation: a random number of magnets at random places.
    std::vector<int> open = space.open_sites();
    const auto count = random.below(open.size() + 1);
    for (std::uint64_t k = 0; k < count; ++k) {
      const auto pick = k + random.below(open.size() - k);
      std::swap(open[k], open[pick]);
      genome.magnet_on[open[k]] = 1;
    }
  }
  return genome;
}

// Index of the parent chosen by roulette on fitness 1/J (infeasible: 0); uniform if none is
// feasible.
int roulette(const std::vector<double>& cumulative, RandomStream& random) {
  const double total = cumulative.back();
  if (!(total > 0.0)) return static_cast<int>(random.below(cumulative.size()));
  const double u = random.uniform() * total;
  for (std::size_t i = 0; i < cumulative.size(); ++i) {
    if (u < cumulative[i]) return static_cast<int>(i);
  }
  return static_cast<int>(cumulative.size() - 1);
}

bool better(const LayoutState& a, const LayoutState& b) {
  if (a.feasible != b.feasible) return a.feasible;
  return a.cost < b.cost;
}

}  // namespace

void GeneticSettings::validate() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("GA settings: " + what);
  };
  if (population < 2) fail("population must be >= 2");
  if (generations < 0) fail("generations must be >= 0");
  if (elite_count < 0 || elite_count >= population) fail("elite_count must be in [0, population)");
  if (!(crossover_rate >= 0.0 && crossover_rate <= 1.0)) fail("crossover_rate must be in [0, 1]");
  if (!(mutation_rate >= 0.0 && mutation_rate <= 1.0)) fail("mutation_rate must be in [0, 1]");
  if (stall_generations < 0) fail("stall_generations must be >= 0");
}

SearchResult run_layout_search(const LayoutSearchSpace& space, const SearchRequest& request,
                               const std::function<void(int)>& on_generation) {
  request.weighting.validate();
  request.settings.validate();
  if (!(request.magnet_gap_m > 0.0) || !std::isfinite(request.magnet_gap_m)) {
    throw std::invalid_argument("layout search: the magnet gap must be finite and > 0");
  }
  const GeneticSettings& ga = request.settings;
  const double gap_m = request.magnet_gap_m;
  const Weighting& weighting = request.weighting;
  RandomStream random(request.seed);
  const std::uint64_t mutation_threshold = RandomStream::threshold(ga.mutation_rate);
  const std::vector<int>& unit_choices = space.unit_node_choices();

  SearchResult result;
  std::vector<Individual> current(ga.population), next(ga.population);
  const auto evaluate = [&](Individual& child, std::span<const LayoutState* const> parents) {
    const EvaluationTrace trace =
        space.evaluate(child.genome, gap_m, weighting, parents, child.state);
    ++result.evaluations;
    result.columns_added += trace.columns_added;
    result.from_scratch += trace.base < 0;
  };
  for (Individual& individual : current) {
    individual.genome = random_genome(space, random);
    evaluate(individual, {});
  }

  std::vector<int> order(ga.population);
  std::vector<const LayoutState*> candidates;
  std::vector<double> cumulative(ga.population);
  const auto rank = [&] {
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return better(current[a].state, current[b].state); });
  };
  const auto best_cost = [&] {
    const LayoutState& best = current[order[0]].state;
    return best.feasible ? best.cost : std::numeric_limits<double>::infinity();
  };
  rank();
  result.best_cost_per_generation.push_back(best_cost());
  int unchanged = 0;
  const int genes = space.magnets_move() ? space.sites().count() : 0;
  const int unit_genes = space.units_move() ? space.constraints().unit_count : 0;
  for (int generation = 1; generation <= ga.generations; ++generation) {
    for (int e = 0; e < ga.elite_count; ++e) next[e] = current[order[e]];
    double total = 0.0;
    for (int i = 0; i < ga.population; ++i) {
      const LayoutState& s = current[i].state;
      total += s.feasible ? 1.0 / std::max(s.cost, 1e-300) : 0.0;
      cumulative[i] = total;
    }
    for (int slot = ga.elite_count; slot < ga.population; slot += 2) {
      const int a = roulette(cumulative, random);
      const int b = roulette(cumulative, random);
      Individual& first = next[slot];
      Individual* second = slot + 1 < ga.population ? &next[slot + 1] : nullptr;
      first.genome = current[a].genome;
      LayoutGenome second_genome = current[b].genome;
      if (random.uniform() < ga.crossover_rate) {
        // Uniform crossover: each gene from either parent with probability 1/2, the second child
        // taking the other parent's gene.
        std::uint64_t mask = 0;
        for (int g = 0; g < genes + unit_genes; ++g) {
          if (g % 64 == 0) mask = random.bits();
          if ((mask >> (g % 64)) & 1u) {
            if (g < genes) {
              std::swap(first.genome.magnet_on[g], second_genome.magnet_on[g]);
            } else {
              std::swap(first.genome.unit_nodes[g - genes], second_genome.unit_nodes[g - genes]);
            }
          }
        }
      }
      for (LayoutGenome* genome : {&first.genome, &second_genome}) {
        for (int g = 0; g < genes; ++g) {
          if (random.chance(mutation_threshold)) genome->magnet_on[g] ^= 1u;
        }
        for (int u = 0; u < unit_genes; ++u) {
          if (random.chance(mutation_threshold)) {
            genome->unit_nodes[u] = unit_choices[random.below(unit_choices.size())];
          }
        }
      }
      // Any shape already known this generation may be the base: the parents first, then the
      // whole population and the children so far (a converged population shares most sites).
      candidates.clear();
      candidates.push_back(&current[a].state);
      candidates.push_back(&current[b].state);
      for (const Individual& i : current) candidates.push_back(&i.state);
      for (int k = 0; k < slot; ++k) candidates.push_back(&next[k].state);
      evaluate(first, candidates);
      if (second != nullptr) {
        second->genome = std::move(second_genome);
        candidates.push_back(&first.state);
        evaluate(*second, candidates);
      }
    }
    std::swap(current, next);
    rank();
    const double best = best_cost();
    unchanged = best < result.best_cost_per_generation.back() ? 0 : unchanged + 1;
    result.best_cost_per_generation.push_back(best);
    result.generations_run = generation;
    if (on_generation) on_generation(generation);
    if (ga.stall_generations > 0 && unchanged >= ga.stall_generations) break;
  }

  const Individual& best = current[order[0]];
  result.best_genome = best.genome;
  result.best_layout = space.decode(best.genome, gap_m);
  result.measures = best.state.measures;
  result.reaction_n = best.state.reaction_n;
  result.cost = best.state.cost;
  result.feasible = best.state.feasible;
  return result;
}

}  // namespace maglev::core::layout
