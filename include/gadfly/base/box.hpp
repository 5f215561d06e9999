/// @file box.hpp  The simulation volume: lower corner, side lengths, periodicity per axis.
#pragma once

#include <array>

#include "gadfly/base/types.hpp"

namespace gadfly {

/// Simulation box. Periodic axes wrap with the nearest-image convention; a non-cubic periodic
/// box (a Sod tube of 2 x 0.25 x 0.25) is allowed. Axes >= kDim are collapsed (length 0).
struct Box {
  Vec3 lo{0, 0, 0};                          ///< lower corner
  Vec3 len{0, 0, 0};                         ///< side lengths (0 for an open, unbounded axis)
  std::array<bool, 3> periodic{false, false, false};  ///< periodic per axis

  /// True if any axis is periodic.
  bool any_periodic() const { return periodic[0] || periodic[1] || periodic[2]; }
  /// Largest side (GADGET's scalar Header/BoxSize for a non-cubic box).
  double max_side() const {
    double m = len[0];
    for (int d = 1; d < 3; ++d) m = len[d] > m ? len[d] : m;
    return m;
  }
  /// Periodic box [0, L_d) on the first dim axes.
  static Box periodic_box(const Vec3& sides, int dim) {
    Box b;
    for (int d = 0; d < 3; ++d) {
      b.len[d] = d < dim ? sides[d] : 0.0;
      b.periodic[d] = d < dim && sides[d] > 0;
    }
    return b;
  }
};

}  // namespace gadfly
