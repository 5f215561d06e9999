#include "gadfly/hydro/h_solver.hpp"

#include <algorithm>
#include <cmath>

namespace gadfly::hydro {

HStatus h_solver_step(const HSolverSettings& s, HIterState& st, double& H, double n_eff,
                      double f_tilde) {
  const double nt = s.target;
  const int k = ++st.iteration;  // 1-based index of this evaluation
  // Tolerance relaxation against stalls (numerics.md 2.2 item 5, GIZMO).
  double tol = s.tolerance;
  if (k > 1) tol = std::min(0.25 * nt, s.tolerance * std::pow(nt / (16.0 * s.tolerance), 0.1 * k));
  if (std::fabs(n_eff - nt) <= tol) return HStatus::Converged;
  // A clamped value was evaluated once more: stop there (numerics.md 2.2 item 6).
  if (st.at_limit) {
    const bool below_wants_more = n_eff < nt && s.h_max > 0 && H >= s.h_max;
    const bool above_wants_less = n_eff > nt && H <= s.h_min;
    if (below_wants_more || above_wants_less) return HStatus::Converged;
    st.at_limit = false;
  }
  if (k >= s.max_iterations) return HStatus::Failed;

  // Bracket (item 3).
  if (n_eff < nt)
    st.left = std::max(st.left, H);
  else
    st.right = st.right > 0 ? std::min(st.right, H) : H;
  if (st.left > 0 && st.right > 0 && (st.right - st.left) < 1e-3 * st.left)
    return HStatus::Converged;

  // Newton step in ln H (item 4).
  const double D = s.dim;
  const double ratio = nt / std::max(n_eff, 1e-300);
  double delta;
  if (n_eff <= 1.0) {
    delta = 1.4;  // (almost) only the particle itself inside H: grow fast
  } else if (st.left > 0 && st.right > 0) {
    delta = f_tilde * std::log(ratio) / D;
    if (k > 1) {
      const double cap = 0.2 * std::log(st.right / st.left);
      delta = std::clamp(delta, -cap, cap);
    }
  } else {
    const double fk = (k > 2 && f_tilde < 1) ? 0.5 * (f_tilde + 1) : f_tilde;
    const bool near = n_eff > 0.1 * nt && n_eff < 2 * nt;
    if (st.right == 0) {  // only a lower bound: H must grow
      const double d0 = std::log(ratio) / D;
      delta = near ? std::min(fk * d0, d0 + 0.231) : d0;
    } else {  // only an upper bound: H must shrink
      const double d0 = std::max(std::log(ratio) / D, -1.535);
      delta = near ? std::max(fk * d0, d0 - 0.231) : d0;
    }
  }
  double h_new = H * std::exp(delta);
  if (st.left > 0 && st.right > 0 && !(h_new > st.left && h_new < st.right)) {
    // Safeguarded bisection in ln H.
    h_new = std::clamp(h_new, st.left, st.right);
    h_new = std::cbrt(h_new * st.left * st.right);
  }
  // Clamp to [h_min, h_max] (item 6).
  if (s.h_max > 0 && h_new >= s.h_max) {
    h_new = s.h_max;
    st.at_limit = true;
  }
  if (h_new <= s.h_min) {
    h_new = s.h_min;
    st.at_limit = true;
  }
  H = h_new;
  return HStatus::Continue;
}

}  // namespace gadfly::hydro
