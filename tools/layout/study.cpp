#include "tools/layout/study.h"

#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace maglev::layout_tool {

StudyPlan StudyPlan::paper() {
  StudyPlan plan;
  for (const double wz : {0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0}) {
    plan.weightings.push_back({wz, 1.0 - wz});
  }
  for (int mm = 40; mm <= 80; mm += 5) plan.gaps_m.push_back(mm * 1e-3);
  return plan;
}

void StudyPlan::validate() const {
  if (weightings.empty() || gaps_m.empty() || runs < 1) {
    throw std::invalid_argument("study: needs at least one weighting, one gap and one run");
  }
  if (first_run < 0) throw std::invalid_argument("study: the first run number must be >= 0");
  for (const ly::Weighting& w : weightings) w.validate();
  for (const double g : gaps_m) {
    if (!(g > 0.0) || !std::isfinite(g)) {
      throw std::invalid_argument("study: magnet gaps must be finite and > 0");
    }
  }
  settings.validate();
}

StudyRun plan_entry(const StudyPlan& plan, int index) {
  StudyRun entry;
  const int per_weighting = static_cast<int>(plan.gaps_m.size()) * plan.runs;
  entry.weighting = index / per_weighting;
  entry.gap = (index % per_weighting) / plan.runs;
  entry.run = plan.first_run + index % plan.runs;
  entry.request.weighting = plan.weightings[entry.weighting];
  entry.request.magnet_gap_m = plan.gaps_m[entry.gap];
  entry.request.settings = plan.settings;
  entry.request.seed = {
      plan.seed,
      static_cast<std::uint32_t>(std::lround(1000.0 * entry.request.weighting.mean_weight)),
      static_cast<std::uint32_t>(std::lround(1e6 * entry.request.magnet_gap_m)),
      static_cast<std::uint32_t>(entry.run)};
  return entry;
}

std::vector<StudyRun> run_study(const ly::LayoutSearchSpace& space, const StudyPlan& plan,
                                int threads, StudyProgress* progress) {
  plan.validate();
  const int total = plan.size();
  std::vector<StudyRun> runs(total);
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto worker = [&] {
    for (int index = next++; index < total; index = next++) {
      try {
        StudyRun entry = plan_entry(plan, index);
        entry.result = ly::run_layout_search(space, entry.request, [&](int) {
          if (progress != nullptr) ++progress->generations;
        });
        if (progress != nullptr) {
          progress->generations += plan.settings.generations - entry.result.generations_run;
          ++progress->runs;
        }
        runs[index] = std::move(entry);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = total;  // the others stop after their current run
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(threads, 1); ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return runs;
}

int best_run_of_weighting(const std::vector<StudyRun>& runs, int weighting) {
  int best = -1;
  for (int i = 0; i < static_cast<int>(runs.size()); ++i) {
    const StudyRun& r = runs[i];
    if (r.weighting != weighting || !r.result.feasible) continue;
    if (best < 0 || r.result.cost < runs[best].result.cost) best = i;
  }
  return best;
}

}  // namespace maglev::layout_tool
