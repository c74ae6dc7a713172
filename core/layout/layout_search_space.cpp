#include "core/layout/layout_search_space.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/layout/superpose.h"

namespace maglev::core::layout {

namespace fp = flexible_plate;

SearchVariables parse_search_variables(const std::string& text) {
  if (text == "magnets") return SearchVariables::kMagnets;
  if (text == "units") return SearchVariables::kUnits;
  if (text == "both") return SearchVariables::kUnitsAndMagnets;
  throw std::invalid_argument("search variables: expected magnets | units | both, got '" + text +
                              "'");
}

const char* to_string(SearchVariables variables) {
  switch (variables) {
    case SearchVariables::kMagnets:
      return "magnets";
    case SearchVariables::kUnits:
      return "units";
    case SearchVariables::kUnitsAndMagnets:
      return "both";
  }
  return "?";
}

LayoutState::LayoutState(const LayoutState& other)
    : site_load_n(other.site_load_n),
      on_words(other.on_words),
      field_m(other.field_m),
      reaction_n(other.reaction_n),
      resultant(other.resultant),
      measures(other.measures),
      cost(other.cost),
      feasible(other.feasible),
      magnet_count(other.magnet_count),
      units_m(other.units_m) {}

LayoutState& LayoutState::operator=(const LayoutState& other) {
  if (this == &other) return *this;
  site_load_n = other.site_load_n;
  on_words = other.on_words;
  field_m = other.field_m;
  reaction_n = other.reaction_n;
  resultant = other.resultant;
  measures = other.measures;
  cost = other.cost;
  feasible = other.feasible;
  magnet_count = other.magnet_count;
  units_m = other.units_m;
  return *this;  // the workspace stays this object's own
}

LayoutSearchSpace::LayoutSearchSpace(const fp::PlateGrid& grid, const fp::PermanentMagnetLaw& law,
                                     std::span<const fp::PlanePoint> reference_units_m,
                                     const LayoutConstraints& constraints,
                                     SearchVariables variables)
    : constraints_(constraints),
      variables_(variables),
      sites_((constraints.validate(grid.parameters()), grid.parameters()), constraints),
      reference_units_m_(reference_units_m.begin(), reference_units_m.end()) {
  const fp::PlateParameters& plate = grid.parameters();
  if (!units_move()) {
    const std::string why = constraints_.unit_violation(plate, reference_units_m_);
    if (!why.empty())
      throw std::invalid_argument("layout search: the fixed units break the rules: " + why);
  }
  // The columns the search will superpose: every site's stencil, and where units may stand.
  std::vector<int> nodes;
  std::vector<fp::BilinearStencil> site_stencils;
  for (int s = 0; s < sites_.count(); ++s) {
    site_stencils.push_back(grid.stencil(sites_.position(s)));
    for (int k = 0; k < 4; ++k) {
      if (site_stencils.back().weight[k] != 0.0) nodes.push_back(site_stencils.back().node[k]);
    }
  }
  if (units_move()) {
    const double reach = constraints_.unit_half_width_m + constraints_.edge_margin_m;
    for (int node = 0; node < grid.node_count(); ++node) {
      const double x = grid.x_m(node), y = grid.y_m(node);
      if (x >= reach - 1e-9 && x <= plate.length_x_m - reach + 1e-9 && y >= reach - 1e-9 &&
          y <= plate.width_y_m - reach + 1e-9) {
        unit_node_choices_.push_back(node);
      }
    }
    nodes.insert(nodes.end(), unit_node_choices_.begin(), unit_node_choices_.end());
  } else {
    for (const fp::PlanePoint& p : reference_units_m_) {
      const fp::BilinearStencil s = grid.stencil(p);
      for (int k = 0; k < 4; ++k) {
        if (s.weight[k] != 0.0) nodes.push_back(s.node[k]);
      }
    }
  }
  objective_ = std::make_unique<LayoutObjective>(grid, law, reference_units_m_, nodes);
  // Fig. 4's interaction factor for every lattice distance (and 1 for a magnet alone).
  for (int d2 = 0; d2 <= sites_.max_offset2(); ++d2) {
    interaction_factor_.push_back(law.interaction_factor(sites_.pitch_m() * std::sqrt(double(d2))));
  }
  interaction_factor_.push_back(1.0);
  const FreePlateGreen& green = objective_->green();
  const int n = grid.node_count();
  const int count = sites_.count();

  // Free responses and resultants of a unit load at each site.
  site_columns_.setZero(n, count);
  site_resultants_.setZero(3, count);
  for (int s = 0; s < count; ++s) {
    for (int k = 0; k < 4; ++k) {
      const double w = site_stencils[s].weight[k];
      if (w == 0.0) continue;
      site_columns_.col(s) += w * green.column(site_stencils[s].node[k]);
      site_resultants_.col(s) += w * green.rigid_modes().row(site_stencils[s].node[k]).transpose();
    }
  }
  base_resultant_ = objective_->gravity_resultant();
  site_open_.assign(count, 1);
  if (units_move()) {
    base_field_m_ = objective_->gravity_response_m();
    for (int s = 0; s < count; ++s) open_sites_.push_back(s);
  } else {
    // Fixed units: turn every column into the supported shape and its reactions, once.
    const UnitSupports supports(green, reference_units_m_);
    supports.solve(objective_->gravity_response_m(), base_resultant_, base_field_m_,
                   base_reaction_n_);
    site_reactions_.setZero(supports.unit_count(), count);
    Eigen::VectorXd w, r;
    for (int s = 0; s < count; ++s) {
      supports.solve(site_columns_.col(s), site_resultants_.col(s), w, r);
      site_columns_.col(s) = w;
      site_reactions_.col(s) = r;
      for (const fp::PlanePoint& u : reference_units_m_) {
        if (constraints_.magnet_blocked_by_unit(sites_.position(s), u)) site_open_[s] = 0;
      }
      if (site_open_[s]) open_sites_.push_back(s);
    }
    if (magnets_move() && open_sites_.empty()) {
      throw std::invalid_argument(
          "layout constraints are impossible: the units cover every magnet site");
    }
  }
}

LayoutGenome LayoutSearchSpace::reference_genome() const {
  LayoutGenome g;
  g.magnet_on.assign(sites_.count(), 0);
  if (units_move()) {
    for (const fp::PlanePoint& p : reference_units_m_) {
      g.unit_nodes.push_back(objective_->grid().node_at(p));
    }
  }
  return g;
}

std::string LayoutSearchSpace::unit_violation(const LayoutGenome& genome) const {
  if (!units_move()) return "";
  const fp::PlateGrid& grid = objective_->grid();
  std::vector<fp::PlanePoint> units;
  for (const int node : genome.unit_nodes) units.push_back({grid.x_m(node), grid.y_m(node)});
  return constraints_.unit_violation(grid.parameters(), units);
}

void LayoutSearchSpace::site_loads(const LayoutGenome& genome, double gap_m,
                                   LayoutState& out) const {
  const int count = sites_.count();
  out.effective_on.assign(count, 0);
  out.site_load_n.assign(count, 0.0);
  out.on_words.assign((count + 63) / 64, 0);
  out.magnet_count = 0;
  if (!magnets_move()) return;
  const bool moving = units_move();
  for (int s = 0; s < count; ++s) {
    if (!genome.magnet_on[s] || !site_open_[s]) continue;
    bool open = true;
    for (std::size_t u = 0; moving && open && u < out.units_m.size(); ++u) {
      open = !constraints_.magnet_blocked_by_unit(sites_.position(s), out.units_m[u]);
    }
    out.effective_on[s] = open ? 1 : 0;
  }
  out.on_words.assign((count + 63) / 64, 0);
  for (int s = 0; s < count; ++s) {
    if (out.effective_on[s]) out.on_words[s / 64] |= std::uint64_t{1} << (s % 64);
  }
  const double pull_n = objective_->law().force_n(gap_m);
  const int alone = static_cast<int>(interaction_factor_.size()) - 1;
  for (int s = 0; s < count; ++s) {
    if (!out.effective_on[s]) continue;
    const int d2 = sites_.nearest_on_offset2(s, out.effective_on);
    out.site_load_n[s] = -pull_n * interaction_factor_[d2 < 0 ? alone : d2];
    ++out.magnet_count;
  }
}

EvaluationTrace LayoutSearchSpace::evaluate(const LayoutGenome& genome, double gap_m,
                                            const Weighting& weighting,
                                            std::span<const LayoutState* const> parents,
                                            LayoutState& out) const {
  const fp::PlateGrid& grid = objective_->grid();
  out.units_m.clear();
  if (units_move()) {
    for (const int node : genome.unit_nodes)
      out.units_m.push_back({grid.x_m(node), grid.y_m(node)});
  } else {
    out.units_m = reference_units_m_;
  }
  site_loads(genome, gap_m, out);
  const int count = sites_.count();

  // The closest known shape by the magnets that act (64 sites per popcount, so the whole
  // population can be searched), unless adding every magnet from scratch is cheaper.
  EvaluationTrace trace;
  int best_bits = count + 1;
  for (std::size_t p = 0; p < parents.size(); ++p) {
    const LayoutState* parent = parents[p];
    if (parent == nullptr || parent == &out || parent->on_words.size() != out.on_words.size() ||
        parent->field_m.size() == 0) {
      continue;
    }
    int bits = 0;
    for (std::size_t w = 0; w < out.on_words.size() && bits < best_bits; ++w) {
      bits += std::popcount(parent->on_words[w] ^ out.on_words[w]);
    }
    if (bits < best_bits) {
      best_bits = bits;
      trace.base = static_cast<int>(p);
    }
  }
  if (trace.base >= 0) {
    // Neighbours of a changed site may change too (their nearest magnet): count the loads.
    const LayoutState& parent = *parents[trace.base];
    int diff = 0;
    for (int s = 0; s < count && diff <= out.magnet_count; ++s) {
      diff += parent.site_load_n[s] != out.site_load_n[s];
    }
    if (diff > out.magnet_count) trace.base = -1;
  }
  const bool fixed_units = !units_move();
  const int n = static_cast<int>(base_field_m_.size());
  out.coefficients.clear();
  out.columns.clear();
  const double* base = base_field_m_.data();
  if (trace.base >= 0) {
    const LayoutState& parent = *parents[trace.base];
    base = parent.field_m.data();
    out.resultant = parent.resultant;
    if (fixed_units) out.reaction_n = parent.reaction_n;
    for (int s = 0; s < count; ++s) {
      const double delta = out.site_load_n[s] - parent.site_load_n[s];
      if (delta == 0.0) continue;
      out.coefficients.push_back(delta);
      out.columns.push_back(site_columns_.col(s).data());
    }
  } else {
    out.resultant = base_resultant_;
    if (fixed_units) out.reaction_n = base_reaction_n_;
    for (int s = 0; s < count; ++s) {
      const double load = out.site_load_n[s];
      if (load == 0.0) continue;
      out.coefficients.push_back(load);
      out.columns.push_back(site_columns_.col(s).data());
    }
  }
  // The sites' reactions and resultants are short; the shape is the one long sum.
  for (std::size_t k = 0; k < out.columns.size(); ++k) {
    const auto s = static_cast<Eigen::Index>((out.columns[k] - site_columns_.data()) / n);
    out.resultant += out.coefficients[k] * site_resultants_.col(s);
    if (fixed_units) out.reaction_n += out.coefficients[k] * site_reactions_.col(s);
  }
  trace.columns_added = static_cast<int>(out.columns.size());
  out.field_m.resize(n);
  const DeflectionMeasures field_measures =
      superpose_and_measure(base, out.coefficients, out.columns, out.field_m.data(), n);

  const double infinity = std::numeric_limits<double>::infinity();
  if (fixed_units) {
    out.measures = field_measures;
  } else {
    if (!constraints_.unit_violation(grid.parameters(), out.units_m).empty()) {
      out.measures = {infinity, infinity};
      out.cost = infinity;
      out.feasible = false;
      out.reaction_n.setZero(static_cast<Eigen::Index>(out.units_m.size()));
      return trace;
    }
    if (!out.supports) {
      out.supports = std::make_unique<UnitSupports>(objective_->green(), out.units_m);
    } else {
      out.supports->set_units(out.units_m);
    }
    out.measures = out.supports->solve_and_measure(out.field_m, out.resultant, out.deflection_m,
                                                   out.reaction_n);
  }
  out.cost = weighting.cost(out.measures, objective_->reference());
  out.feasible =
      std::isfinite(out.cost) && out.reaction_n.minCoeff() >= constraints_.min_unit_force_n;
  return trace;
}

Layout LayoutSearchSpace::decode(const LayoutGenome& genome, double gap_m) const {
  LayoutState state;
  const fp::PlateGrid& grid = objective_->grid();
  if (units_move()) {
    for (const int node : genome.unit_nodes)
      state.units_m.push_back({grid.x_m(node), grid.y_m(node)});
  } else {
    state.units_m = reference_units_m_;
  }
  site_loads(genome, gap_m, state);
  Layout layout{state.units_m, {}, gap_m};
  for (int s = 0; s < sites_.count(); ++s) {
    if (state.effective_on[s]) layout.magnets_m.push_back(sites_.position(s));
  }
  return layout;
}

}  // namespace maglev::core::layout
