/// @file gizmo_cell.hpp  GIZMO cell (particle) slope limiter, stage 1 default (numerics.md 4.6.1;
/// Hopkins 2015, sec. 2.4 and appendix B).
///
///   a_lo = min(|D^max|, |D^min|), a_hi = max(|D^max|, |D^min|), a = min(a_lo + s a_hi, a_hi),
///   beta = a / (alpha_lim d_i |g|),  alpha = min(1, beta),
/// with positivity for rho, P, u: phi_floor = min{phi, max[0, 1e-56 phi, min((phi + phi^min)/2,
/// phi - a)]}, beta <= (phi - phi_floor) / (d_i |g|). The limiter is isotropic: it uses the
/// smaller deviation in every direction. Note: with alpha_lim = 0.25 a face at distance r/2 <=
/// d_i/2 may be extrapolated by up to 2 a (beyond the neighbour extrema); the pairwise face
/// limiter (stage 2) bounds it. alpha_lim >= 0.5 keeps midpoint faces within the extrema.
/// Note: as written in numerics.md 4.6.1 the positivity bound is beta <= (phi - phi_floor) /
/// (d_i |g|) with phi_floor ~ phi - a away from zero, i.e. beta <= a / (d_i |g|): for positive
/// fields it is 1/alpha_lim = 4 times stricter than the alpha_lim rule even for smooth data
/// (open question for numerics.md; implemented as written).
#pragma once

#include <algorithm>
#include <cmath>

#include "gadfly/hydro/limiters/limiter_types.hpp"

namespace gadfly::hydro::limiters {

/// numerics.md 4.6.1: alpha_lim = min[0.5, 0.25 + 0.25 (N_cond - 100) / 100] for N_cond > 100.
inline double gizmo_alpha_lim(double n_cond) {
  return n_cond > 100.0 ? std::min(0.5, 0.25 + 0.25 * (n_cond - 100.0) / 100.0) : 0.25;
}

struct GizmoCellLimiter {
  static constexpr const char* kName = "gizmo";
  static constexpr bool kNeedsNeighbourPass = false;
  static constexpr double kAlphaLim = 0.25;
  static constexpr double kPositivityFraction = 1e-56;

  /// Gradient factor alpha in [0, 1] for bounds b and unlimited gradient norm grad_norm.
  static double cell_factor(const CellBounds& b, double grad_norm, const CellLimiterParams& p) {
    if (!(grad_norm > 0.0) || !(b.d > 0.0)) return 1.0;
    const double up = std::abs(b.dmax);
    const double down = std::abs(b.dmin);
    const double a_lo = std::min(up, down);
    const double a_hi = std::max(up, down);
    const double a = std::min(a_lo + p.overshoot * a_hi, a_hi);
    double beta = a / (p.alpha_lim * b.d * grad_norm);
    if (p.positive) {
      const double phi_min = b.phi + b.dmin;
      const double floor =
          std::min(b.phi, std::max({0.0, kPositivityFraction * b.phi,
                                    std::min(0.5 * (b.phi + phi_min), b.phi - a)}));
      beta = std::min(beta, (b.phi - floor) / (b.d * grad_norm));
    }
    return std::clamp(beta, 0.0, 1.0);
  }

  /// No per-neighbour constraint: 1.
  static double neighbour_factor(const CellBounds&, const NeighbourStep&) { return 1.0; }
};

}  // namespace gadfly::hydro::limiters
