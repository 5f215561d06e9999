/// @file hll.hpp  HLL approximate Riemann solver (Harten, Lax & van Leer 1983; Toro 2009
/// sec. 10.3; numerics.md 4.9.2).
///
/// Flux F = [S_R F_L - S_L F_R + S_L S_R (U_R - U_L)] / (S_R - S_L) for S_L <= 0 <= S_R,
/// F_L (S_L > 0), F_R (S_R < 0) (Toro 2009 eq. 10.21). HLL has no contact wave; as "P*, S*" it
/// returns the pressure and velocity of the HLL average state
/// U_hll = [S_R U_R - S_L U_L + F_L - F_R] / (S_R - S_L) (Toro 2009 eq. 10.20). Its velocity is
/// the HLLC contact speed S* of the same wave speeds; the pressure is evaluated in the frame
/// moving with S* (no cancellation of a large kinetic energy) as
///   P_hll = P_L + (gamma - 1) [rho_L w_L^2 / 2 + ((S_R - v_R)(E'_R - E'_L) - (v_R - v_L) E'_L
///           + P_L w_L - P_R w_R) / (S_R - S_L)],
/// w_K = v_K - S*, E'_K = P_K / (gamma - 1) + rho_K w_K^2 / 2 (E' of the average state written
/// as E'_L plus a correction), which is exactly P for a pure contact. Default wave speeds: Einfeldt
/// (1988) (HLLE), which keeps the average state physical (Einfeldt et al. 1991); a negative P_hll
/// is set to 0 and flagged kStatusPositivityClip.
#pragma once

#include "gadfly/hydro/riemann/hllc.hpp"
#include "gadfly/hydro/riemann/riemann_state.hpp"
#include "gadfly/hydro/riemann/wave_speeds.hpp"

namespace gadfly::hydro::riemann {

/// HLL with the wave-speed estimate `Speeds` (default Einfeldt: HLLE).
template <class Speeds = EinfeldtWaveSpeeds>
struct HllRiemannT {
  static constexpr const char* kName = "hll";
  using WaveSpeedEstimate = Speeds;

  /// Pressure and velocity of the HLL average state (as P*, S*).
  static StarState solve(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas) {
    if (!valid_state(L) || !valid_state(R)) return bad_input_star();
    const WaveSpeeds s = Speeds::estimate(L, R, gas);
    StarState st = HllcRiemannT<Speeds>::star(L, R, s, gas);  // S* = v_hll
    if ((st.status & kStatusDegenerate) && !(s.left < s.right)) return st;
    const double v = st.S;
    const double wl = L.v - v;
    const double wr = R.v - v;
    const double el = L.P / (gas.gamma - 1.0) + 0.5 * L.rho * wl * wl;
    const double er = R.P / (gas.gamma - 1.0) + 0.5 * R.rho * wr * wr;
    const double corr =
        ((s.right - R.v) * (er - el) - (R.v - L.v) * el + L.P * wl - R.P * wr) / (s.right - s.left);
    double p = L.P + (gas.gamma - 1.0) * (0.5 * L.rho * wl * wl + corr);
    int status = st.status & ~kStatusPositivityClip;
    if (!(p >= 0.0)) {
      p = 0.0;
      status |= kStatusPositivityClip;
    }
    return {p, v, st.vacuum, status};
  }

  /// HLL flux (Toro 2009 eq. 10.21), face frame.
  static FaceFlux flux(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas) {
    if (!valid_state(L) || !valid_state(R)) return nan_flux();
    const WaveSpeeds s = Speeds::estimate(L, R, gas);
    if (s.left >= 0.0) return physical_flux(L, gas);
    if (s.right <= 0.0) return physical_flux(R, gas);
    const FaceFlux fl = physical_flux(L, gas);
    const FaceFlux fr = physical_flux(R, gas);
    const double inv = 1.0 / (s.right - s.left);
    const double ss = s.left * s.right;
    return {(s.right * fl.mass - s.left * fr.mass + ss * (R.rho - L.rho)) * inv,
            (s.right * fl.momentum - s.left * fr.momentum + ss * (R.rho * R.v - L.rho * L.v)) * inv,
            (s.right * fl.energy - s.left * fr.energy +
             ss * (total_energy(R, gas) - total_energy(L, gas))) *
                inv};
  }
};

/// HLL with Einfeldt wave speeds (HLLE).
using HllRiemann = HllRiemannT<EinfeldtWaveSpeeds>;

}  // namespace gadfly::hydro::riemann
