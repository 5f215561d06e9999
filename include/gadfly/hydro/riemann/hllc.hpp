/// @file hllc.hpp  HLLC approximate Riemann solver (Toro, Spruce & Speares 1994; Toro 2009
/// sec. 10.4; numerics.md 4.9.3).
///
/// With wave speeds S_L < S_R and a_K = rho_K (S_K - v_K) (a_L < 0 < a_R):
///   S* = [P_R - P_L + a_L v_L - a_R v_R] / (a_L - a_R)              (Toro 2009 eq. 10.37)
///   P* = P_L + a_L (S* - v_L) = P_R + a_R (S* - v_R)                  (Toro 2009 eq. 10.36)
/// evaluated as S* = v_L + [P_R - P_L - a_R (v_R - v_L)] / (a_L - a_R) and P* = the mean of the
/// two equal forms, so that a pure contact or a uniform state gives S* = v and P* = P exactly.
/// S* equals the velocity of the HLL average state (hll.hpp). A negative P* (strong expansion)
/// is set to 0 and flagged kStatusPositivityClip; wave speeds that do not bracket the states
/// (a_L >= 0 or a_R <= 0, only with vacuum input) are flagged kStatusDegenerate.
#pragma once

#include <cmath>

#include "gadfly/hydro/riemann/riemann_state.hpp"
#include "gadfly/hydro/riemann/wave_speeds.hpp"

namespace gadfly::hydro::riemann {

/// HLLC with the wave-speed estimate `Speeds` (default: simple Gaburov-Nitadori bounds, the
/// first stage of GIZMO's chain, numerics.md 4.9.5).
template <class Speeds = SimpleWaveSpeeds>
struct HllcRiemannT {
  static constexpr const char* kName = "hllc";
  using WaveSpeedEstimate = Speeds;

  /// Star pressure P* and contact speed S* of the HLLC star region.
  static StarState solve(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas) {
    if (!valid_state(L) || !valid_state(R)) return bad_input_star();
    return star(L, R, Speeds::estimate(L, R, gas), gas);
  }

  /// Star state for given wave speeds `s` (shared with HllRiemannT).
  static StarState star(const PrimitiveState& L, const PrimitiveState& R, const WaveSpeeds& s,
                        const GasLaw& gas) {
    int status = kStatusOk;
    const double al = L.rho * (s.left - L.v);
    const double ar = R.rho * (s.right - R.v);
    if (!(al < 0.0 && ar > 0.0) && !(al <= 0.0 && ar >= 0.0 && al < ar)) {
      return {0.0, 0.0, vacuum_problem(L, R, gas), kStatusDegenerate};
    }
    if (!(al < 0.0 && ar > 0.0)) status |= kStatusDegenerate;  // one vacuum side: a_K = 0
    const double sstar = L.v + (R.P - L.P - ar * (R.v - L.v)) / (al - ar);
    double pstar = 0.5 * (L.P + R.P + al * (sstar - L.v) + ar * (sstar - R.v));
    const bool vac = vacuum_problem(L, R, gas);
    if (vac) status |= kStatusVacuum;
    if (pstar < 0.0) {
      pstar = 0.0;
      status |= kStatusPositivityClip;
    }
    return {pstar, sstar, vac, status};
  }

  /// Full HLLC flux (Toro 2009 eqs. 10.38-10.39; numerics.md 4.9.3), face frame. For 3D MFV
  /// add the passively advected transverse parts with the upwind side K (S* >= 0: L):
  /// F_perp = F_m v_perp,K and F_E += F_m |v_perp,K|^2 / 2.
  static FaceFlux flux(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas) {
    if (!valid_state(L) || !valid_state(R)) return nan_flux();
    const WaveSpeeds s = Speeds::estimate(L, R, gas);
    if (s.left >= 0.0) return physical_flux(L, gas);
    if (s.right <= 0.0) return physical_flux(R, gas);
    const StarState st = star(L, R, s, gas);
    // U*_K (Toro 2009 eq. 10.39) needs only S*, not the (possibly clipped) P*.
    return st.S >= 0.0 ? star_flux(L, s.left, st.S, gas) : star_flux(R, s.right, st.S, gas);
  }

 private:
  /// F*_K = F_K + S_K (U*_K - U_K) with U*_K of Toro 2009 eq. 10.39.
  static FaceFlux star_flux(const PrimitiveState& K, double sk, double sstar, const GasLaw& gas) {
    if (!(K.rho > 0.0)) return {0.0, 0.0, 0.0};  // vacuum side: F_K = 0 and U*_K = 0
    const FaceFlux f = physical_flux(K, gas);
    const double e = total_energy(K, gas);
    const double factor = K.rho * (sk - K.v) / (sk - sstar);
    const double u_mass = factor;
    const double u_mom = factor * sstar;
    const double u_energy =
        factor * (e / K.rho + (sstar - K.v) * (sstar + K.P / (K.rho * (sk - K.v))));
    return {f.mass + sk * (u_mass - K.rho), f.momentum + sk * (u_mom - K.rho * K.v),
            f.energy + sk * (u_energy - e)};
  }
};

/// HLLC with GIZMO's first-stage (simple) wave speeds.
using HllcRiemann = HllcRiemannT<SimpleWaveSpeeds>;

}  // namespace gadfly::hydro::riemann
