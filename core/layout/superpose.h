#pragma once

#include <span>

#include "core/layout/deflection_cost.h"

namespace maglev::core::layout {

/// out = base + Σ_k coefficient[k]·column[k] over n nodes, and J_Z, J_D of out, in one pass over
/// the nodes in blocks that stay in L1: a block of out is loaded once, every column's block is
/// added to it, then it is measured and stored. Adding the columns one whole vector at a time
/// would stream out through the caches once per column; this streams only the columns, which is
/// what makes an evaluation cost about one column read per changed magnet. out may alias base.
/// Sums use eight fixed partial sums per lane position, so the result is the same bit for bit
/// whatever vector width the compiler picks (no reassociation: the build is not -ffast-math),
/// and an AVX2 clone is chosen at run time where the CPU has one (same bits: no FMA).
DeflectionMeasures superpose_and_measure(const double* base, std::span<const double> coefficient,
                                         std::span<const double* const> column, double* out, int n);

}  // namespace maglev::core::layout
