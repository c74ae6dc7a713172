// The study's figures as SVG: layouts on the plate, J over generations, the measures per weighting.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/layout/layout_constraints.h"
#include "core/layout/layout_objective.h"
#include "tools/layout/study.h"

namespace maglev::layout_tool {

/// One plate drawn: its layout, its shape and two lines of text under it.
struct LayoutPanel {
  std::string title;
  std::string caption;
  ly::Layout layout;
  Eigen::VectorXd deflection_m;  ///< per grid node
};

/// One panel per weighting (its best layout, re-evaluated on the general path for its shape) and
/// the reference (units only, paper Fig. 3). `worst_check` is set to the largest difference
/// between a best layout's J on the general path and the J its run reported.
std::vector<LayoutPanel> best_layout_panels(const ly::LayoutSearchSpace& space,
                                            const StudyPlan& plan,
                                            const std::vector<StudyRun>& runs, double& worst_check);

/// The paper's Figs. 8 and 9 in one picture: each panel is the 800×600 mm plate, its deflection
/// shaded cell by cell (red down, blue up, white flat; the same scale ±`shade_limit_m` in every
/// panel, so the panels compare), the units as their footprints and the magnets as their squares.
std::string layouts_svg(const core::flexible_plate::PlateGrid& grid,
                        const ly::LayoutConstraints& constraints,
                        const std::vector<LayoutPanel>& panels, double shade_limit_m);

/// The best J after each generation of each weighting's best run (one trace per weighting), and
/// the reference J = 1.
std::string convergence_svg(const StudyPlan& plan, const std::vector<StudyRun>& runs);

/// The paper's Fig. 6: J_Z/J_Z0, J_D/J_D0 and J of each weighting's best layout against W_Z.
std::string measures_svg(const ly::LayoutSearchSpace& space, const StudyPlan& plan,
                         const std::vector<StudyRun>& runs);

}  // namespace maglev::layout_tool
