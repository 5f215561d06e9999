/// @file wave_speeds.hpp  Wave-speed estimates S_L, S_R for the HLL and HLLC solvers.
///
/// numerics.md 4.9.3 (a)-(c) plus Davis (1988). All are Galilean covariant (they shift with the
/// velocities), which the solvers rely on. Each is a type with one static function
/// `estimate(L, R, gas)`; a solver takes the estimate as a template parameter.
#pragma once

#include <algorithm>
#include <cmath>

#include "gadfly/hydro/riemann/riemann_state.hpp"

namespace gadfly::hydro::riemann {

/// (a) Simple bounds of Gaburov & Nitadori (2011), GIZMO's first try (numerics.md 4.9.3 a):
/// S_L = min(v_L, v_R) - max(c_L, c_R), S_R = max(v_L, v_R) + max(c_L, c_R). A widened Davis
/// (1988) estimate; the default of HllcRiemann and of stage 1 of the solver chain.
struct SimpleWaveSpeeds {
  static constexpr const char* kName = "simple";
  /// Wave-speed bounds for the states L, R.
  static WaveSpeeds estimate(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas) {
    const double c = std::max(sound_speed(L, gas), sound_speed(R, gas));
    return {std::min(L.v, R.v) - c, std::max(L.v, R.v) + c};
  }
};

/// Davis (1988) direct bounds: S_L = min(v_L - c_L, v_R - c_R), S_R = max(v_L + c_L, v_R + c_R)
/// (Toro 2009 eq. 10.48).
struct DavisWaveSpeeds {
  static constexpr const char* kName = "davis";
  /// Wave-speed bounds for the states L, R.
  static WaveSpeeds estimate(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas) {
    const double cl = sound_speed(L, gas);
    const double cr = sound_speed(R, gas);
    return {std::min(L.v - cl, R.v - cr), std::max(L.v + cl, R.v + cr)};
  }
};

/// (b) Einfeldt (1988) bounds with Roe averages, as in Batten et al. (1997) (numerics.md
/// 4.9.3 b; Toro 2009 eqs. 10.49-10.52): S_L = min(v_L - c_L, v~ - c~), S_R = max(v_R + c_R,
/// v~ + c~), c~^2 = (gamma - 1)(h~ - v~^2 / 2) floored at 1e-30 (c~ >= 1e-15). Only the normal
/// velocity enters: the transverse shear term of the 3D Roe average, which raises c~, is left
/// out (the Riemann states here are 1D). The default of HllRiemann (HLLE, positively
/// conservative, Einfeldt et al. 1991).
struct EinfeldtWaveSpeeds {
  static constexpr const char* kName = "einfeldt";
  static constexpr double kMinRoeSoundSpeed = 1e-15;
  /// Wave-speed bounds for the states L, R.
  static WaveSpeeds estimate(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas) {
    const double cl = sound_speed(L, gas);
    const double cr = sound_speed(R, gas);
    const double sl = std::sqrt(std::max(L.rho, 0.0));
    const double sr = std::sqrt(std::max(R.rho, 0.0));
    const double w = sl + sr;
    if (!(w > 0.0)) return {std::min(L.v - cl, R.v - cr), std::max(L.v + cl, R.v + cr)};
    const double kh = gas.gamma / (gas.gamma - 1.0);
    // Specific total enthalpies h = gamma/(gamma-1) P/rho + v^2/2 times sqrt(rho) (vacuum: 0).
    const double hl = L.rho > 0.0 ? sl * (kh * L.P / L.rho + 0.5 * L.v * L.v) : 0.0;
    const double hr = R.rho > 0.0 ? sr * (kh * R.P / R.rho + 0.5 * R.v * R.v) : 0.0;
    const double v_roe = (sl * L.v + sr * R.v) / w;
    const double h_roe = (hl + hr) / w;
    const double c2 = (gas.gamma - 1.0) * (h_roe - 0.5 * v_roe * v_roe);
    const double c_roe = std::max(std::sqrt(std::max(c2, 0.0)), kMinRoeSoundSpeed);
    return {std::min(L.v - cl, v_roe - c_roe), std::max(R.v + cr, v_roe + c_roe)};
  }
};

/// (c) Pressure-based estimate (Toro 2009 sec. 10.5.2, eqs. 10.59-10.60; numerics.md 4.9.3 c):
/// S_L = v_L - c_L q_L, S_R = v_R + c_R q_R, q_K = 1 if p_PV <= P_K else
/// sqrt(1 + G2 (p_PV / P_K - 1)).
struct PressureWaveSpeeds {
  static constexpr const char* kName = "pressure";
  /// Wave-speed bounds for the states L, R.
  static WaveSpeeds estimate(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas) {
    const double cl = sound_speed(L, gas);
    const double cr = sound_speed(R, gas);
    const double ppv =
        std::max(0.0, 0.5 * (L.P + R.P) - 0.125 * (R.v - L.v) * (L.rho + R.rho) * (cl + cr));
    const double ql = ppv <= L.P ? 1.0 : std::sqrt(1.0 + gas.g2 * (ppv / L.P - 1.0));
    const double qr = ppv <= R.P ? 1.0 : std::sqrt(1.0 + gas.g2 * (ppv / R.P - 1.0));
    return {L.v - cl * ql, R.v + cr * qr};
  }
};

}  // namespace gadfly::hydro::riemann
