/// @file softening.hpp  GADGET's spline softening (numerics.md 6.1; Springel 2005 eq. 4 and
/// GADGET-2's force kernel): the potential and force of a unit point mass smoothed with the M4
/// kernel of support h_s = 2.8 eps, eps the Plummer-equivalent softening. Newtonian for
/// r >= h_s; phi(0) = -G m / eps, the Plummer value.
#pragma once

#include <cmath>

namespace gadfly::gravity {

/// Spline support radius of a Plummer-equivalent softening eps (numerics.md 6.1).
inline constexpr double kSplineSupportPerEps = 2.8;

/// Softened pair terms of a unit mass at distance r (squared: r2) with support h >= 0:
/// force factor f with a = -G m x f (f = 1/r^3 outside h) and potential p with phi = G m p
/// (p = -1/r outside h; h = 0: Newtonian). r2 must be > 0. Written without branches (every
/// piece is evaluated and one selected), so that loops over pairs vectorise
/// (gravity/interactions.hpp).
inline void softened_pair(double r2, double h, double& f, double& p) {
  const double r = std::sqrt(r2);
  const double rinv = 1.0 / r;
  const double hinv = 1.0 / h;
  const double u = r * hinv, u2 = u * u;
  const double h3inv = hinv * hinv * hinv;
  // u < 1/2: g(u) = 32/3 - 192/5 u^2 + 32 u^3; W2(u) = 16/3 u^2 - 48/5 u^4 + 32/5 u^5 - 14/5
  const double f_in = h3inv * (10.666666666666667 + u2 * (32.0 * u - 38.4));
  const double p_in = hinv * (-2.8 + u2 * (5.333333333333333 + u2 * (6.4 * u - 9.6)));
  // 1/2 <= u < 1: g(u) = 64/3 - 48 u + 192/5 u^2 - 32/3 u^3 - 1/(15 u^3)
  // W2(u) = 1/(15 u) + 32/3 u^2 - 16 u^3 + 48/5 u^4 - 32/15 u^5 - 16/5
  const double f_mid = h3inv * (21.333333333333333 - 48.0 * u + 38.4 * u2 -
                                10.666666666666667 * u2 * u - 0.066666666666666667 / (u2 * u));
  const double p_mid =
      hinv * (-3.2 + 0.066666666666666667 / u +
              u2 * (10.666666666666667 + u * (-16.0 + u * (9.6 - 2.1333333333333333 * u))));
  f = u >= 1 ? rinv * rinv * rinv : (u < 0.5 ? f_in : f_mid);
  p = u >= 1 ? -rinv : (u < 0.5 ? p_in : p_mid);
}

/// Softened potential factor at r = 0 (phi = G m p0): -2.8 / h = -1 / eps.
inline double softened_potential_at_zero(double h) {
  return -2.8 / h;
}

}  // namespace gadfly::gravity
