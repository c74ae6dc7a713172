// Cost of one evaluation of paper 003's layout objective (issue 16), superposed as the GA does it,
// next to what a direct FDM solve of the same layout costs, measured in the same run:
//   superposed/scratch   fixed units, every magnet's supported column added to the gravity shape
//   superposed/child     the GA's case: a child built on its parent's shape (the loads that differ)
//   units_move/child     units moved too: free responses plus the 8×8 support system
//   direct/factored      one back-substitution on the once-factored supported plate (PlateStatics)
//   direct/fresh         assemble and factor the plate with the layout's supports, then solve
//   ga_run               one whole GA run (32 × 300), per evaluation
// Each row's J_Z/J_D computation over the 4941 nodes is included. The table at the end prints the
// superposed per-evaluation times against the direct ones.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>

#include "core/flexible_plate/plate_statics.h"
#include "core/layout/direct_supported_solve.h"
#include "core/layout/genetic_search.h"
#include "core/layout/random_stream.h"

namespace {

namespace fp = maglev::core::flexible_plate;
namespace ly = maglev::core::layout;

const std::vector<fp::PlanePoint> kUnits(fp::kPaper003UnitPositions.begin(),
                                         fp::kPaper003UnitPositions.end());
const ly::Weighting kEven{0.5, 0.5};
constexpr double kGap_m = 0.05;

const fp::PlateGrid& grid() {
  static const fp::PlateGrid g;
  return g;
}

const ly::LayoutSearchSpace& space(ly::SearchVariables variables) {
  static std::map<ly::SearchVariables, std::unique_ptr<ly::LayoutSearchSpace>> spaces;
  auto& s = spaces[variables];
  if (!s)
    s = std::make_unique<ly::LayoutSearchSpace>(grid(), fp::PermanentMagnetLaw{}, kUnits,
                                                ly::LayoutConstraints{}, variables);
  return *s;
}

ly::LayoutGenome random_genome(const ly::LayoutSearchSpace& s, std::uint32_t seed, double density) {
  const std::uint32_t words[] = {seed};
  ly::RandomStream random(words);
  ly::LayoutGenome g = s.reference_genome();
  for (const int site : s.open_sites()) g.magnet_on[site] = random.uniform() < density;
  return g;
}

// The child differs from its parent in `changed` sites (a converged GA population: ~20 columns).
ly::LayoutGenome mutate(const ly::LayoutSearchSpace& s, ly::LayoutGenome g, int changed,
                        std::uint32_t seed) {
  const std::uint32_t words[] = {seed};
  ly::RandomStream random(words);
  for (int k = 0; k < changed; ++k) {
    const int site = s.open_sites()[random.below(s.open_sites().size())];
    g.magnet_on[site] ^= 1u;
  }
  return g;
}

void superposed_scratch(benchmark::State& state) {
  const auto& s = space(ly::SearchVariables::kMagnets);
  const ly::LayoutGenome g = random_genome(s, 1, 0.5);
  ly::LayoutState out;
  for (auto _ : state) {
    s.evaluate(g, kGap_m, kEven, {}, out);
    benchmark::DoNotOptimize(out.cost);
  }
  state.counters["magnets"] = out.magnet_count;
}

void superposed_child(benchmark::State& state) {
  const auto& s = space(ly::SearchVariables::kMagnets);
  const ly::LayoutGenome parent_genome = random_genome(s, 1, 0.5);
  ly::LayoutState parent, out;
  s.evaluate(parent_genome, kGap_m, kEven, {}, parent);
  const ly::LayoutGenome child = mutate(s, parent_genome, static_cast<int>(state.range(0)), 2);
  const ly::LayoutState* parents[] = {&parent};
  ly::EvaluationTrace trace;
  for (auto _ : state) {
    trace = s.evaluate(child, kGap_m, kEven, parents, out);
    benchmark::DoNotOptimize(out.cost);
  }
  state.counters["columns"] = trace.columns_added;
}

void units_move_child(benchmark::State& state) {
  const auto& s = space(ly::SearchVariables::kUnitsAndMagnets);
  const ly::LayoutGenome parent_genome = random_genome(s, 1, 0.5);
  ly::LayoutState parent, out;
  s.evaluate(parent_genome, kGap_m, kEven, {}, parent);
  ly::LayoutGenome child = mutate(s, parent_genome, 20, 2);
  child.unit_nodes[0] += 1;  // one unit moved by a grid step
  const ly::LayoutState* parents[] = {&parent};
  for (auto _ : state) {
    s.evaluate(child, kGap_m, kEven, parents, out);
    benchmark::DoNotOptimize(out.cost);
  }
}

void direct_factored(benchmark::State& state) {
  const auto& s = space(ly::SearchVariables::kMagnets);
  const fp::PlateStatics statics(grid(), kUnits);
  const ly::Layout layout = s.decode(random_genome(s, 1, 0.5), kGap_m);
  for (auto _ : state) {
    Eigen::VectorXd f = grid().self_weight_load_n();
    f += fp::permanent_magnet_load_n(grid(), s.objective().law(), layout.magnets_m, kGap_m);
    const fp::StaticSolution sol = statics.solve(f);
    const ly::DeflectionMeasures m = ly::measure_deflection(sol.deflection_m);
    benchmark::DoNotOptimize(kEven.cost(m, s.reference()));
  }
}

void direct_fresh(benchmark::State& state) {
  const auto& s = space(ly::SearchVariables::kMagnets);
  const ly::Layout layout = s.decode(random_genome(s, 1, 0.5), kGap_m);
  for (auto _ : state) {
    Eigen::VectorXd f = grid().self_weight_load_n();
    f += fp::permanent_magnet_load_n(grid(), s.objective().law(), layout.magnets_m, kGap_m);
    const fp::PlateStatics statics(grid(), layout.units_m);
    const ly::DeflectionMeasures m = ly::measure_deflection(statics.solve(f).deflection_m);
    benchmark::DoNotOptimize(kEven.cost(m, s.reference()));
  }
}

void ga_run(benchmark::State& state) {
  const auto& s = space(ly::SearchVariables::kMagnets);
  ly::SearchRequest request;
  request.weighting = kEven;
  request.magnet_gap_m = kGap_m;
  std::uint32_t seed = 0;
  long evaluations = 0;
  for (auto _ : state) {
    request.seed = {++seed};
    const ly::SearchResult r = ly::run_layout_search(s, request);
    evaluations += r.evaluations;
    benchmark::DoNotOptimize(r.cost);
  }
  state.counters["evaluations"] =
      static_cast<double>(evaluations) / static_cast<double>(state.iterations());
}

BENCHMARK(superposed_scratch)->Unit(benchmark::kMicrosecond);
BENCHMARK(superposed_child)->Arg(20)->Unit(benchmark::kMicrosecond);
BENCHMARK(units_move_child)->Unit(benchmark::kMicrosecond);
BENCHMARK(direct_factored)->Unit(benchmark::kMicrosecond);
BENCHMARK(direct_fresh)->Unit(benchmark::kMillisecond);
BENCHMARK(ga_run)->Unit(benchmark::kMillisecond)->Iterations(3);

/// Collects each row's wall and CPU time per iteration (per evaluation for ga_run) for the table.
class Collect : public benchmark::ConsoleReporter {
 public:
  struct Times {
    double wall_s = 0.0, cpu_s = 0.0;
  };
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      Times t{run.real_accumulated_time / static_cast<double>(run.iterations),
              run.cpu_accumulated_time / static_cast<double>(run.iterations)};
      const auto it = run.counters.find("evaluations");
      if (it != run.counters.end() && it->second.value > 0) {
        t.wall_s /= it->second.value;
        t.cpu_s /= it->second.value;
      }
      times[run.benchmark_name()] = t;
    }
  }
  std::map<std::string, Times> times;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Collect reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto find = [&](const std::string& prefix) {
    for (const auto& [name, t] : reporter.times) {
      if (name.rfind(prefix, 0) == 0) return t;
    }
    return Collect::Times{};
  };
  const Collect::Times factored = find("direct_factored"), fresh = find("direct_fresh");
  std::printf(
      "\nper evaluation, this run        wall us    CPU us   factored solve / it   "
      "fresh factor+solve / it\n");
  const auto row = [&](const char* label, const Collect::Times& t) {
    if (t.cpu_s <= 0.0) return;
    std::printf("%-30s %9.2f %9.2f %21.1f %25.0f\n", label, 1e6 * t.wall_s, 1e6 * t.cpu_s,
                factored.cpu_s / t.cpu_s, fresh.cpu_s / t.cpu_s);
  };
  row("superposed, from scratch", find("superposed_scratch"));
  row("superposed, child (20 sites)", find("superposed_child"));
  row("superposed, units moved", find("units_move_child"));
  row("GA run, per evaluation", find("ga_run"));
  row("direct: factored solve", factored);
  row("direct: factor + solve", fresh);
  std::printf("(ratios on CPU time; the machine's load moves wall time: see uptime)\n");
  benchmark::Shutdown();
  return 0;
}
