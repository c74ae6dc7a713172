#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/layout/deflection_cost.h"
#include "core/layout/layout_constraints.h"
#include "core/layout/layout_objective.h"
#include "core/layout/magnet_sites.h"
#include "core/layout/unit_supports.h"

namespace maglev::core::layout {

/// What the search may change. Paper 003 places the magnets with the five units fixed where the
/// plate without magnets sags least (§2.2); moving the units is that preliminary placement, and
/// both together is the joint problem.
enum class SearchVariables { kMagnets, kUnits, kUnitsAndMagnets };

/// Parses "magnets" | "units" | "both"; throws std::invalid_argument otherwise.
SearchVariables parse_search_variables(const std::string& text);
const char* to_string(SearchVariables variables);

/// One GA individual's genes: a bit per magnet site (MagnetSites numbering) and, when the units
/// move, the grid node of each unit (units sit on FDM nodes, as the plant needs them).
struct LayoutGenome {
  std::vector<std::uint8_t> magnet_on;
  std::vector<int> unit_nodes;
  bool operator==(const LayoutGenome&) const = default;
};

/// An individual's statics as the search keeps them, so a child can be evaluated from its
/// parent's field by the loads that differ. `field_m` is the deflection when the units are fixed
/// and the free response G·f when they move (the supports are then solved per evaluation).
struct LayoutState {
  std::vector<double> site_load_n;  ///< downward nodal load of each site's magnet (−pull), or 0
  std::vector<std::uint64_t> on_words;  ///< the sites whose magnet acts, 64 per word
  Eigen::VectorXd field_m;
  Eigen::VectorXd reaction_n;  ///< per unit [N]
  Eigen::Vector3d resultant = Eigen::Vector3d::Zero();
  DeflectionMeasures measures;
  double cost = 0.0;
  bool feasible = false;
  int magnet_count = 0;
  // Workspace (kept so evaluations allocate nothing once warmed up).
  Eigen::VectorXd deflection_m;
  std::vector<std::uint8_t> effective_on;
  std::vector<flexible_plate::PlanePoint> units_m;
  std::vector<double> coefficients;
  std::vector<const double*> columns;
  std::unique_ptr<UnitSupports> supports;
  LayoutState() = default;
  LayoutState(const LayoutState& other);
  LayoutState& operator=(const LayoutState& other);
};

/// How an evaluation was done: from which parent (−1: from scratch) and how many site columns it
/// added (for the benchmark and the tests of the incremental path).
struct EvaluationTrace {
  int base = -1;
  int columns_added = 0;
};

/// The GA's view of paper 003's objective, precomputed for one plate, one magnet law, one set of
/// rules and one choice of variables, and shared read-only by every run and thread. Everything
/// per evaluation is superposition on columns built here once, on LayoutObjective's one factor:
/// with fixed units, each magnet site's column is the *supported* deflection (and the reactions)
/// under a unit load there, so a layout's shape is w_gravity + Σ load_s·column_s with no solve at
/// all; with moving units, the columns are the free responses G·b_s and each evaluation adds the
/// units' small support system (UnitSupports::set_units, m·N). A child is evaluated from the
/// parent whose site loads differ least (a converged population differs in a few sites), or from
/// scratch when that is cheaper; both are the same sum, so the choice changes only rounding
/// (≲1e-13 relative, tested). The reference is the given units with no magnets (J_Z0, J_D0).
class LayoutSearchSpace {
 public:
  /// Throws std::invalid_argument when the rules are impossible (LayoutConstraints::validate), the
  /// reference units break them, or no magnet site is left when only magnets move.
  LayoutSearchSpace(const flexible_plate::PlateGrid& grid,
                    const flexible_plate::PermanentMagnetLaw& law,
                    std::span<const flexible_plate::PlanePoint> reference_units_m,
                    const LayoutConstraints& constraints, SearchVariables variables);

  const LayoutObjective& objective() const { return *objective_; }
  const LayoutConstraints& constraints() const { return constraints_; }
  const MagnetSites& sites() const { return sites_; }
  SearchVariables variables() const { return variables_; }
  bool units_move() const { return variables_ != SearchVariables::kMagnets; }
  bool magnets_move() const { return variables_ != SearchVariables::kUnits; }
  const DeflectionMeasures& reference() const { return objective_->reference(); }
  /// Sites a magnet may use (with fixed units: those no unit covers).
  const std::vector<int>& open_sites() const { return open_sites_; }
  /// Grid nodes a unit may sit on (moving units only: inside the plate with margins).
  const std::vector<int>& unit_node_choices() const { return unit_node_choices_; }
  /// The reference layout as a genome (no magnets; the reference units' nodes when they move).
  LayoutGenome reference_genome() const;

  /// Evaluates genome at gap_m under weighting into out, from the closest of `parents` (states of
  /// genomes already evaluated at the same gap, any of which may be null) or from scratch.
  EvaluationTrace evaluate(const LayoutGenome& genome, double gap_m, const Weighting& weighting,
                           std::span<const LayoutState* const> parents, LayoutState& out) const;
  /// The genome as a layout (units' positions, the magnets that act, the gap).
  Layout decode(const LayoutGenome& genome, double gap_m) const;
  /// Why the genome's units break the rules, or "" (always "" when the units are fixed).
  std::string unit_violation(const LayoutGenome& genome) const;

 private:
  void site_loads(const LayoutGenome& genome, double gap_m, LayoutState& out) const;

  LayoutConstraints constraints_;
  SearchVariables variables_;
  MagnetSites sites_;
  std::unique_ptr<LayoutObjective> objective_;
  std::vector<flexible_plate::PlanePoint> reference_units_m_;
  std::vector<int> open_sites_;
  std::vector<std::uint8_t> site_open_;  // fixed units: not covered by a unit
  std::vector<int> unit_node_choices_;
  std::vector<double> interaction_factor_;  // by squared lattice offset; last entry: no neighbour
  Eigen::MatrixXd site_columns_;            // N × sites
  Eigen::MatrixXd site_reactions_;          // units × sites (fixed units)
  Eigen::MatrixXd site_resultants_;         // 3 × sites
  Eigen::VectorXd base_field_m_;
  Eigen::VectorXd base_reaction_n_;
  Eigen::Vector3d base_resultant_;
};

}  // namespace maglev::core::layout
