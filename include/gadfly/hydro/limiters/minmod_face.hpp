/// @file minmod_face.hpp  Pairwise minmod face limiter (numerics.md 4.6.3, pairwise variant).
///
/// Along the pair: delta_g = g_i . (x_j - x_i) = (phi0_i - phi_i) / frac, delta_c = phi_j - phi_i,
/// delta = minmod(delta_g, delta_c) = sign(delta_c) min(|delta_g|, |delta_c|) if delta_g delta_c
/// > 0 else 0, and phi_{i,f} = phi_i + frac delta: the face value stays between phi_i and phi_j.
#pragma once

#include <algorithm>
#include <cmath>

#include "gadfly/hydro/limiters/limiter_types.hpp"

namespace gadfly::hydro::limiters {

struct MinmodFaceLimiter {
  static constexpr const char* kName = "minmod";

  /// Limited face value of side i from its extrapolation phi0_i (face at frac of r_ij).
  static double limit_face(double phi0_i, double phi_i, double phi_j, double frac,
                           const FaceLimiterParams&) {
    if (!(frac > 0.0)) return phi_i;
    const double dg = (phi0_i - phi_i) / frac;
    const double dc = phi_j - phi_i;
    const double d = dg * dc > 0.0 ? std::copysign(std::min(std::abs(dg), std::abs(dc)), dc) : 0.0;
    return phi_i + frac * d;
  }

  /// Both face values of the pair ij (face at frac_i = |x_f - x_i| / r_ij).
  static void limit_pair(double& face_i, double& face_j, double phi_i, double phi_j, double frac_i,
                         const FaceLimiterParams& p) {
    const double fi = limit_face(face_i, phi_i, phi_j, frac_i, p);
    face_j = limit_face(face_j, phi_j, phi_i, 1.0 - frac_i, p);
    face_i = fi;
  }
};

}  // namespace gadfly::hydro::limiters
