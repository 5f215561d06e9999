/// @file riemann_state.hpp  States, results and gas law shared by the Riemann solvers.
///
/// The Riemann problem is posed in the face frame along the face normal (numerics.md 4.8): the
/// left state L is particle i's reconstructed face state, the right state R particle j's, and
/// `v` is the normal velocity relative to the face (v_K = (v_K - v_f) . n, n from i to j). Every
/// solver returns at least the star pressure P* and the contact speed S* in that frame
/// (numerics.md 4.9), which is all MFM needs (numerics.md 4.10); the full solvers also give the
/// 1D flux (mass, normal momentum, energy) for MFV and for testing.
#pragma once

#include <cmath>
#include <limits>

namespace gadfly::hydro::riemann {

/// Ideal gas with adiabatic index gamma and Toro's (2009, eq. 4.8 / numerics.md 4.9) constants
/// G1..G6, computed once per gas (implicitly constructible from gamma).
struct GasLaw {
  double gamma;
  double g1;  ///< (gamma - 1) / (2 gamma)
  double g2;  ///< (gamma + 1) / (2 gamma)
  double g4;  ///< 2 / (gamma - 1)
  double g5;  ///< 2 / (gamma + 1)
  double g6;  ///< (gamma - 1) / (gamma + 1)

  /// Gas law with adiabatic index `gamma_in` (> 1).
  constexpr GasLaw(double gamma_in)  // NOLINT(google-explicit-constructor): GasLaw g = 1.4;
      : gamma(gamma_in),
        g1((gamma_in - 1.0) / (2.0 * gamma_in)),
        g2((gamma_in + 1.0) / (2.0 * gamma_in)),
        g4(2.0 / (gamma_in - 1.0)),
        g5(2.0 / (gamma_in + 1.0)),
        g6((gamma_in - 1.0) / (gamma_in + 1.0)) {}
};

/// One side of the Riemann problem: density, normal velocity in the face frame, pressure.
struct PrimitiveState {
  double rho;
  double v;  ///< normal velocity relative to the face frame
  double P;
};

/// Bits of StarState::status (0 = clean solution). Fall-backs and safeguards are never silent.
inline constexpr int kStatusOk = 0;
inline constexpr int kStatusVacuum = 1 << 0;          ///< initial or generated vacuum, P* = 0
inline constexpr int kStatusPositivityClip = 1 << 1;  ///< negative P* of the formula set to 0
inline constexpr int kStatusBisection = 1 << 2;       ///< exact solver: Newton gave up, bisected
inline constexpr int kStatusNotConverged = 1 << 3;    ///< exact solver: no convergence at all
inline constexpr int kStatusBadInput = 1 << 4;        ///< rho < 0, P < 0 or non-finite input
inline constexpr int kStatusDegenerate = 1 << 5;      ///< wave speeds do not bracket the states
inline constexpr int kStatusPressureFloor = 1 << 6;   ///< chain: P* <= floor set to floor, S* = 0
inline constexpr int kStatusVacuumPrecheck = 1 << 7;  ///< chain: GIZMO vacuum pre-check fired
inline constexpr int kStatusFailed = 1 << 8;          ///< chain: every stage gave a bad P*

/// Star (intermediate) state: pressure P* and contact speed S* in the face frame.
struct StarState {
  double P;     ///< star pressure P* (>= 0)
  double S;     ///< contact (star) speed S* relative to the face
  bool vacuum;  ///< a vacuum side or a generated vacuum (exact criterion, Toro 2009 eq. 4.40)
  int status;   ///< kStatus* bits
};

/// 1D flux through the face, per unit area, in the face frame.
struct FaceFlux {
  double mass;
  double momentum;  ///< normal momentum
  double energy;    ///< total energy
};

/// Waves bounding the Riemann fan: S_L < S_R (numerics.md 4.9.3).
struct WaveSpeeds {
  double left;
  double right;
};

/// Sound speed c = sqrt(gamma P / rho), 0 for a vacuum state (rho <= 0 or P <= 0).
inline double sound_speed(const PrimitiveState& w, const GasLaw& gas) {
  return (w.rho > 0.0 && w.P > 0.0) ? std::sqrt(gas.gamma * w.P / w.rho) : 0.0;
}

/// Total energy per unit volume E = P / (gamma - 1) + rho v^2 / 2.
inline double total_energy(const PrimitiveState& w, const GasLaw& gas) {
  return w.P / (gas.gamma - 1.0) + 0.5 * w.rho * w.v * w.v;
}

/// Physical 1D Euler flux F(W) = (rho v, rho v^2 + P, v (E + P)).
inline FaceFlux physical_flux(const PrimitiveState& w, const GasLaw& gas) {
  const double m = w.rho * w.v;
  return {m, m * w.v + w.P, w.v * (total_energy(w, gas) + w.P)};
}

/// MFM flux in the face frame for a face moving with the contact (numerics.md 4.10):
/// F_m = 0, F_p = P*, F_E = P* S*. The caller de-boosts with F_E += P* v_f . n.
inline FaceFlux mfm_flux(const StarState& s) {
  return {0.0, s.P, s.P * s.S};
}

/// True if the state is usable by a solver: finite, rho >= 0 and P >= 0 (numerics.md 4.8.5).
inline bool valid_state(const PrimitiveState& w) {
  return std::isfinite(w.rho) && std::isfinite(w.v) && std::isfinite(w.P) && w.rho >= 0.0 &&
         w.P >= 0.0;
}

/// True if the state is a vacuum (rho = 0 or P = 0; Toro 2009 sec. 4.6).
inline bool is_vacuum(const PrimitiveState& w) {
  return !(w.rho > 0.0) || !(w.P > 0.0);
}

/// True if the states are a vacuum problem: a vacuum side, or Toro's (2009, eq. 4.40)
/// pressure-positivity condition violated, v_R - v_L >= G4 (c_L + c_R) (generated vacuum).
inline bool vacuum_problem(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas) {
  return is_vacuum(L) || is_vacuum(R) ||
         R.v - L.v >= gas.g4 * (sound_speed(L, gas) + sound_speed(R, gas));
}

/// Star state returned for unusable input: P* = S* = 0 with kStatusBadInput.
inline StarState bad_input_star() {
  return {0.0, 0.0, false, kStatusBadInput};
}

/// A quiet NaN flux, returned with bad input so that it cannot be used unnoticed.
inline FaceFlux nan_flux() {
  const double n = std::numeric_limits<double>::quiet_NaN();
  return {n, n, n};
}

}  // namespace gadfly::hydro::riemann
