// What a study writes: every run's best layout and J (CSV), J over generations (CSV), a summary.
#pragma once

#include <string>
#include <vector>

#include "tools/layout/study.h"

namespace maglev::layout_tool {

/// runs.csv: one row per run in plan order, every number printed so the same seed gives the same
/// file byte for byte (no timings in it). Columns: weighting (Table 1 pattern, 1-based), w_z, w_d,
/// gap_m, run, seed (the run's seed words, ':'-joined), j, j_z_m, j_d_m, j_z_ratio (J_Z/J_Z0),
/// j_d_ratio, feasible, magnet_count, magnet_pull_n (weight − Σ unit forces), min_unit_force_n,
/// unit_forces_n, units_m and magnets_m ("x:y" pairs in metres, ';'-separated), evaluations,
/// generations.
std::string runs_csv(const ly::LayoutSearchSpace& space, const std::vector<StudyRun>& runs);

/// history.csv: per run, the best J after the initial population and after each generation.
std::string history_csv(const std::vector<StudyRun>& runs);

/// summary.md: the reference (J_Z0, J_D0), the best layout per weighting (the paper's Fig. 6/8
/// choice: lowest J over its gaps and runs), the best J per weighting and gap, and `notes`.
std::string summary_markdown(const ly::LayoutSearchSpace& space, const StudyPlan& plan,
                             const std::vector<StudyRun>& runs, const std::string& notes);

/// The per-weighting table of summary_markdown as plain text for a terminal.
std::string best_table_text(const ly::LayoutSearchSpace& space, const StudyPlan& plan,
                            const std::vector<StudyRun>& runs);

}  // namespace maglev::layout_tool
