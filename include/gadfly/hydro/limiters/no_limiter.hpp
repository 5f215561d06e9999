/// @file no_limiter.hpp  No limiting: the cell and face interfaces return their input unchanged
/// (MFM_CELL_LIMITER = none, MFM_FACE_LIMITER = none; numerics.md 4.6).
#pragma once

#include "gadfly/hydro/limiters/limiter_types.hpp"

namespace gadfly::hydro::limiters {

struct NoLimiter {
  static constexpr const char* kName = "none";
  static constexpr bool kNeedsNeighbourPass = false;

  /// 1: the gradient is kept.
  static double cell_factor(const CellBounds&, double, const CellLimiterParams&) { return 1.0; }

  /// 1: the gradient is kept.
  static double neighbour_factor(const CellBounds&, const NeighbourStep&) { return 1.0; }

  /// phi0_i: the extrapolated face value is kept.
  static double limit_face(double phi0_i, double, double, double, const FaceLimiterParams&) {
    return phi0_i;
  }

  /// Keeps both face values.
  static void limit_pair(double&, double&, double, double, double, const FaceLimiterParams&) {}
};

}  // namespace gadfly::hydro::limiters
