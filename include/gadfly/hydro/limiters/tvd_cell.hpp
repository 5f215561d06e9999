/// @file tvd_cell.hpp  TVD / minmod-type cell limiter (Hess & Springel 2010 style; numerics.md
/// 4.6.3).
///
///   alpha = min_j clip[(phi_j - phi_i) / (g . (x_j - x_i) / 2), 0, 1]   (zero denominators
///   skipped),
/// so the value reconstructed half-way to any neighbour stays between phi_i and phi_j (TVD along
/// every pair). Needs a pass over the neighbours once g is known.
#pragma once

#include <algorithm>

#include "gadfly/hydro/limiters/limiter_types.hpp"

namespace gadfly::hydro::limiters {

struct TvdCellLimiter {
  static constexpr const char* kName = "tvd";
  static constexpr bool kNeedsNeighbourPass = true;

  /// No per-particle constraint: 1.
  static double cell_factor(const CellBounds&, double, const CellLimiterParams&) { return 1.0; }

  /// clip((phi_j - phi_i) / (g . x_ji / 2), 0, 1); 1 for a zero denominator.
  static double neighbour_factor(const CellBounds&, const NeighbourStep& n) {
    if (n.dphi_half == 0.0) return 1.0;
    return std::clamp(n.dphi_pair / n.dphi_half, 0.0, 1.0);
  }
};

}  // namespace gadfly::hydro::limiters
