/// @file h_solver.hpp  The smoothing-length solver shared by all hydro schemes.
///
/// Per particle: bracketing plus Newton iteration in ln H on the number-density constraint
/// N_i(H_i) = V_D H_i^D sum_j W_ij(H_i) = N_target (numerics.md 2.2, GIZMO's scheme). Each call
/// digests one neighbour-loop evaluation and proposes the next H. It never loops forever: a
/// particle that is not converged after max_iterations is reported as failed.
#pragma once

namespace gadfly::hydro {

/// Settings of the h solver (numerics.md 2.2 defaults).
struct HSolverSettings {
  int dim = 3;                 ///< spatial dimension D
  double target = 32;          ///< N_t, DesNumNgb
  double tolerance = 0.05;     ///< Delta N, MaxNumNgbDeviation
  double h_min = 0;            ///< lower clamp on H (0: none)
  double h_max = 0;            ///< upper clamp on H (0: none)
  int max_iterations = 150;    ///< MAXITER: abort beyond this
};

/// Iteration state of one particle.
struct HIterState {
  double left = 0;     ///< lower bracket L (0: unset)
  double right = 0;    ///< upper bracket R (0: unset)
  int iteration = 0;   ///< evaluations digested so far
  bool at_limit = false;  ///< the last proposal was clamped to h_min or h_max
};

/// Outcome of digesting one evaluation.
enum class HStatus { Converged, Continue, Failed };

/// Default tolerance Delta N = max(N_t / 640, 0.05) (numerics.md 2.2, GIZMO).
inline double default_ngb_tolerance(double target) {
  return target / 640.0 > 0.05 ? target / 640.0 : 0.05;
}

/// Digest an evaluation at H with effective neighbour number n_eff and grad-h factor f_tilde;
/// on Continue, H holds the next trial value; on Converged, H is unchanged.
HStatus h_solver_step(const HSolverSettings& s, HIterState& state, double& H, double n_eff,
                      double f_tilde);

}  // namespace gadfly::hydro
