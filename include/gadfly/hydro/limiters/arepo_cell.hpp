/// @file arepo_cell.hpp  AREPO cell slope limiter (Springel 2010, eq. 30; numerics.md 4.6.2).
///
/// For each face ij with d phi_ij = g . (x_f - x_i):
///   psi_ij = D^max / d phi_ij (d phi_ij > 0), D^min / d phi_ij (< 0), 1 (= 0);
///   alpha = min(1, min_j psi_ij),
/// so no face value leaves [phi_i + D^min, phi_i + D^max] (the extrema over i and its neighbours).
/// Needs a pass over the faces once g is known (kNeedsNeighbourPass).
#pragma once

#include <algorithm>

#include "gadfly/hydro/limiters/limiter_types.hpp"

namespace gadfly::hydro::limiters {

struct ArepoCellLimiter {
  static constexpr const char* kName = "arepo";
  static constexpr bool kNeedsNeighbourPass = true;

  /// No per-particle constraint: 1.
  static double cell_factor(const CellBounds&, double, const CellLimiterParams&) { return 1.0; }

  /// psi_ij of Springel (2010) eq. 30, capped at 1.
  static double neighbour_factor(const CellBounds& b, const NeighbourStep& n) {
    const double dphi = n.dphi_face;
    const double psi = dphi > 0.0 ? b.dmax / dphi : (dphi < 0.0 ? b.dmin / dphi : 1.0);
    return std::clamp(psi, 0.0, 1.0);
  }
};

}  // namespace gadfly::hydro::limiters
