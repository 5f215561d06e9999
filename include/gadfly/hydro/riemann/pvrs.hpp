/// @file pvrs.hpp  Primitive-variable Riemann solver (Toro 2009 sec. 9.3; numerics.md 4.9.3 d).
///
/// The linearised star state, GIZMO's last approximate stage before the exact solver:
///   P* = (P_L + P_R)/2 - (v_R - v_L)(rho_L + rho_R)(c_L + c_R)/8,
///   S* = (v_L + v_R)/2 + 2 (P_L - P_R) / [(rho_L + rho_R)(c_L + c_R)],
/// S* clipped to [-S+, S+], S+ = max(|v_L +- c_L|, |v_R +- c_R|). A negative P* is set to 0 and
/// flagged kStatusPositivityClip. It gives no flux of its own (star state only).
#pragma once

#include <algorithm>
#include <cmath>

#include "gadfly/hydro/riemann/riemann_state.hpp"

namespace gadfly::hydro::riemann {

struct PvrsRiemann {
  static constexpr const char* kName = "pvrs";

  /// Linearised star pressure and contact speed.
  static StarState solve(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas) {
    if (!valid_state(L) || !valid_state(R)) return bad_input_star();
    const double cl = sound_speed(L, gas);
    const double cr = sound_speed(R, gas);
    const double rc = (L.rho + R.rho) * (cl + cr);
    const bool vac = vacuum_problem(L, R, gas);
    int status = vac ? kStatusVacuum : kStatusOk;
    if (!(rc > 0.0)) return {0.0, 0.0, vac, status | kStatusDegenerate};
    double p = 0.5 * (L.P + R.P) - 0.125 * (R.v - L.v) * rc;
    const double s_max =
        std::max({std::abs(L.v + cl), std::abs(L.v - cl), std::abs(R.v + cr), std::abs(R.v - cr)});
    const double s = std::clamp(0.5 * (L.v + R.v) + 2.0 * (L.P - R.P) / rc, -s_max, s_max);
    if (!(p >= 0.0)) {
      p = 0.0;
      status |= kStatusPositivityClip;
    }
    return {p, s, vac, status};
  }
};

}  // namespace gadfly::hydro::riemann
