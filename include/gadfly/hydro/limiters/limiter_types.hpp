/// @file limiter_types.hpp  Inputs shared by the MFM slope limiters (numerics.md 4.5-4.6).
///
/// Two stages (numerics.md 4.6). Stage 1, a cell limiter, scales particle i's gradient g of one
/// primitive field by alpha in [0, 1]:
///   alpha = min(L::cell_factor(bounds, |g|, params), min_j L::neighbour_factor(bounds, step_j)),
/// where the second term is only needed if L::kNeedsNeighbourPass (a pass over the neighbours
/// once g is known; otherwise neighbour_factor returns 1). Stage 2, a face limiter, bounds each
/// reconstructed face value: F::limit_face(phi0_i, phi_i, phi_j, frac, params). All functions are
/// pure, inline and branch-light on doubles (no allocation), called per field and per particle
/// or pair, so loops over fields or particles vectorise.
#pragma once

#include <algorithm>
#include <cmath>

namespace gadfly::hydro::limiters {

/// Per-particle, per-field bounds accumulated in the gradient loop (numerics.md 4.5).
struct CellBounds {
  double phi;   ///< phi_i
  double dmax;  ///< Delta^max_i = max_j (phi_j - phi_i), initialised to 0 (so >= 0)
  double dmin;  ///< Delta^min_i = min_j (phi_j - phi_i), initialised to 0 (so <= 0)
  double d;     ///< GIZMO length d_i = max(H_i, r^max_i) (numerics.md 4.6.1; H_i without gravity)
};

/// Parameters of the cell limiters (only the GIZMO limiter uses them).
struct CellLimiterParams {
  double alpha_lim = 0.25;  ///< numerics.md 4.6.1 (gizmo_alpha_lim() for badly conditioned)
  double overshoot = 0.0;   ///< s: 0 with gravity, 0.1 pure hydro, >= 0.1 with viscosity
  bool positive = false;    ///< positivity floor for rho, P, u (numerics.md 4.6.1)
};

/// One neighbour j of particle i for the per-neighbour cell limiters (AREPO, TVD).
struct NeighbourStep {
  double dphi_face;  ///< g . (x_f - x_i), extrapolation to the face ij (AREPO)
  double dphi_half;  ///< g . (x_j - x_i) / 2 (TVD; equals dphi_face for a midpoint face)
  double dphi_pair;  ///< phi_j - phi_i (TVD)
};

/// Parameters of the pairwise face limiters.
struct FaceLimiterParams {
  double psi1 = 0.5;    ///< numerics.md 4.6.4 (GIZMO code; aggressive 0.75, conservative 0)
  double psi2 = 0.375;  ///< GIZMO code and GANDALF; H15 text and SWIFT: 0.25 (numerics.md 9.1)
};

/// |g| of a D-vector.
template <int D>
inline double gradient_norm(const double (&g)[D]) {
  double s = 0.0;
  for (int k = 0; k < D; ++k) s += g[k] * g[k];
  return std::sqrt(s);
}

/// g <- alpha g.
template <int D>
inline void scale_gradient(double (&g)[D], double alpha) {
  for (int k = 0; k < D; ++k) g[k] *= alpha;
}

}  // namespace gadfly::hydro::limiters
