/// @file gizmo_face.hpp  GIZMO pairwise face limiter, stage 2 default (numerics.md 4.6.4;
/// Hopkins 2015, appendix B).
///
/// With Delta = |phi_i - phi_j|, delta_1 = psi1 Delta, delta_2 = psi2 Delta, phi_min/max of the
/// pair, the value at the face phi_bar = phi_i + frac (phi_j - phi_i) (frac = |x_f - x_i| / r_ij)
/// and the sign-preserving bounds
///   phi_+ = phi_max + delta_1 if that has the sign of phi_max, else phi_max / (1 +
///   delta_1/|phi_max|), phi_- = phi_min - delta_1 if that has the sign of phi_min, else phi_min /
///   (1 + delta_1/|phi_min|),
/// the face value of i extrapolated to phi0_i = phi_i + g_i . (x_f - x_i) becomes
///   phi_i < phi_j: max[phi_-, min(min(phi_bar + delta_2, phi_+), phi0_i)],
///   phi_i > phi_j: min[phi_+, max(max(phi_bar - delta_2, phi_-), phi0_i)],
///   phi_i = phi_j: phi_i,
/// and the same with i <-> j (frac -> 1 - frac). Results lie in [phi_-, phi_+]; positive
/// quantities stay positive; a linear field (phi0_i = phi_bar) is left unchanged.
#pragma once

#include <algorithm>
#include <cmath>

#include "gadfly/hydro/limiters/limiter_types.hpp"

namespace gadfly::hydro::limiters {

struct GizmoFaceLimiter {
  static constexpr const char* kName = "gizmo";

  /// Limited face value of side i from its extrapolation phi0_i (numerics.md 4.6.4).
  static double limit_face(double phi0_i, double phi_i, double phi_j, double frac,
                           const FaceLimiterParams& p) {
    if (phi_i == phi_j) return phi_i;
    const double delta = std::abs(phi_i - phi_j);
    const double d1 = p.psi1 * delta;
    const double d2 = p.psi2 * delta;
    const double phi_bar = phi_i + frac * (phi_j - phi_i);
    if (phi_i < phi_j) {
      const double lo = lower_bound(phi_i, d1);
      const double hi = upper_bound(phi_j, d1);
      return std::max(lo, std::min(std::min(phi_bar + d2, hi), phi0_i));
    }
    const double lo = lower_bound(phi_j, d1);
    const double hi = upper_bound(phi_i, d1);
    return std::min(hi, std::max(std::max(phi_bar - d2, lo), phi0_i));
  }

  /// Both face values of the pair ij (face at frac_i = |x_f - x_i| / r_ij).
  static void limit_pair(double& face_i, double& face_j, double phi_i, double phi_j, double frac_i,
                         const FaceLimiterParams& p) {
    const double fi = limit_face(face_i, phi_i, phi_j, frac_i, p);
    face_j = limit_face(face_j, phi_j, phi_i, 1.0 - frac_i, p);
    face_i = fi;
  }

 private:
  /// Sign of x: -1, 0 or +1.
  static int sign(double x) { return (x > 0.0) - (x < 0.0); }

  /// phi_+ (delta_1 > 0): phi_max + delta_1, or phi_max |phi_max| / (|phi_max| + delta_1).
  static double upper_bound(double phi_max, double d1) {
    const double up = phi_max + d1;
    return sign(up) == sign(phi_max) ? up : phi_max * std::abs(phi_max) / (std::abs(phi_max) + d1);
  }

  /// phi_- (delta_1 > 0): phi_min - delta_1, or phi_min |phi_min| / (|phi_min| + delta_1).
  static double lower_bound(double phi_min, double d1) {
    const double lo = phi_min - d1;
    return sign(lo) == sign(phi_min) ? lo : phi_min * std::abs(phi_min) / (std::abs(phi_min) + d1);
  }
};

}  // namespace gadfly::hydro::limiters
