// The paper's layout study as a plan of GA runs, run on a pool of threads.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/layout/genetic_search.h"

namespace maglev::layout_tool {

namespace ly = core::layout;

/// Which runs make the study: every weighting × gap × run. The defaults are paper 003's: Table
/// 1's seven weightings, gaps 40–80 mm in 5 mm steps, ten runs each (630 runs), the GA of
/// core/layout. Each run's random stream is seeded from values, not positions in the plan,
/// {seed, round(1000·W_Z), round(1e6·gap), run}, so a run reproduces alone (maglev-layout
/// optimise) exactly as it ran inside the study, whatever the plan or the thread count.
struct StudyPlan {
  std::vector<ly::Weighting> weightings;
  std::vector<double> gaps_m;
  int runs = 10;
  int first_run = 0;
  std::uint32_t seed = 1;
  ly::GeneticSettings settings;

  /// Table 1 × 40:5:80 mm × 10 runs.
  static StudyPlan paper();
  int size() const { return static_cast<int>(weightings.size() * gaps_m.size()) * runs; }
  /// Throws std::invalid_argument for an empty plan, a bad weighting, gap or GA setting.
  void validate() const;
};

/// One run of the plan and its outcome.
struct StudyRun {
  int weighting = 0;  ///< index into plan.weightings
  int gap = 0;        ///< index into plan.gaps_m
  int run = 0;        ///< run number (first_run + k)
  ly::SearchRequest request;
  ly::SearchResult result;
};

/// The request of plan entry `index` (weighting-major, then gap, then run).
StudyRun plan_entry(const StudyPlan& plan, int index);

/// What run_study has done so far, for a progress display on another thread.
struct StudyProgress {
  std::atomic<long> generations{0};  ///< generations of all runs (a stopped run counts its budget)
  std::atomic<int> runs{0};          ///< finished runs
};

/// Runs every entry of the plan on `threads` threads (each run on one thread, the runs handed out
/// in order), results in plan order. The first exception of any run is rethrown after all
/// threads stop.
std::vector<StudyRun> run_study(const ly::LayoutSearchSpace& space, const StudyPlan& plan,
                                int threads, StudyProgress* progress = nullptr);

/// Index of the best feasible run (lowest J) among runs with weighting w, or −1.
int best_run_of_weighting(const std::vector<StudyRun>& runs, int weighting);

}  // namespace maglev::layout_tool
