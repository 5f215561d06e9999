/// @file exact.hpp  Exact Riemann solver for the ideal gas (Toro 2009, ch. 4; numerics.md 4.9.1).
///
/// Star pressure: root of the pressure function F(p) = f_L(p) + f_R(p) + (v_R - v_L) (Toro 2009
/// eqs. 4.5-4.7), by Newton's method from Toro's adaptive initial guess (PVRS, two-rarefaction or
/// two-shock, Toro 2009 sec. 4.3.2 and 9.5.2). F is increasing and concave, so every Newton
/// iterate after the first lies at or below the root; the iteration keeps a bracket and replaces
/// a step leaving it by bisection, stops at a relative change below kTolerance (1e-8, tighter than
/// the 1e-6 of numerics.md 4.9.1), and after kMaxNewton steps falls back to a log-bisection
/// (kStatusBisection). Vacuum (Toro 2009 sec. 4.6): a vacuum side or a generated vacuum gives
/// P* = 0 and S* the vacuum-front speed as numerics.md 4.9.1 prescribes.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "gadfly/hydro/riemann/riemann_state.hpp"

namespace gadfly::hydro::riemann {

/// Value and derivative of a pressure function.
struct PressureFunction {
  double f;
  double df;
};

struct ExactRiemann {
  static constexpr const char* kName = "exact";
  static constexpr double kTolerance = 1e-8;  ///< relative change of p that ends Newton
  static constexpr int kMaxNewton = 100;
  static constexpr int kMaxBisection = 400;

  /// Toro's f_K(p) and f_K'(p) for side K with sound speed c (Toro 2009 eqs. 4.6-4.7, 4.37).
  static PressureFunction side_function(double p, const PrimitiveState& K, double c,
                                        const GasLaw& gas) {
    if (p > K.P) {  // shock (Rankine-Hugoniot), A_K = G5/rho_K, B_K = G6 P_K
      const double a = gas.g5 / K.rho;
      const double b = gas.g6 * K.P;
      const double q = std::sqrt(a / (p + b));
      return {(p - K.P) * q, q * (1.0 - 0.5 * (p - K.P) / (b + p))};
    }
    const double r = p / K.P;  // rarefaction (isentrope)
    return {gas.g4 * c * (std::pow(r, gas.g1) - 1.0), std::pow(r, -gas.g2) / (K.rho * c)};
  }

  /// F(p) = f_L(p) + f_R(p) + v_R - v_L and F'(p) (Toro 2009 eq. 4.5).
  static PressureFunction pressure_function(double p, const PrimitiveState& L,
                                            const PrimitiveState& R, const GasLaw& gas) {
    const PressureFunction fl = side_function(p, L, sound_speed(L, gas), gas);
    const PressureFunction fr = side_function(p, R, sound_speed(R, gas), gas);
    return {fl.f + fr.f + (R.v - L.v), fl.df + fr.df};
  }

  /// Toro's adaptive initial guess (Toro 2009 sec. 9.5.2, numerics.md 4.9.1): PVRS if the
  /// pressure ratio is below 2 and p_PV lies between the pressures, else TRRS or TSRS.
  static double initial_guess(const PrimitiveState& L, const PrimitiveState& R, double cl,
                              double cr, const GasLaw& gas) {
    const double du = R.v - L.v;
    const double pmin = std::min(L.P, R.P);
    const double pmax = std::max(L.P, R.P);
    // Toro 2009 eq. 9.28 (PVRS)
    const double ppv = std::max(0.0, 0.5 * (L.P + R.P) - 0.125 * du * (L.rho + R.rho) * (cl + cr));
    double p;
    if (pmax < 2.0 * pmin && pmin <= ppv && ppv <= pmax) {
      p = ppv;
    } else if (ppv < pmin) {  // two-rarefaction, Toro 2009 eq. 9.32
      const double num = cl + cr - 0.5 * (gas.gamma - 1.0) * du;
      const double den = cl * std::pow(L.P, -gas.g1) + cr * std::pow(R.P, -gas.g1);
      p = std::pow(num / den, 1.0 / gas.g1);
    } else {  // two-shock, Toro 2009 eq. 9.42 with p_0 = p_PV
      const double gl = std::sqrt(gas.g5 / L.rho / (ppv + gas.g6 * L.P));
      const double gr = std::sqrt(gas.g5 / R.rho / (ppv + gas.g6 * R.P));
      p = (gl * L.P + gr * R.P - du) / (gl + gr);
    }
    return (p > 0.0 && std::isfinite(p)) ? p : 1e-6 * pmin;
  }

  /// Star pressure and contact speed of the exact solution (Toro 2009 ch. 4).
  static StarState solve(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas) {
    if (!valid_state(L) || !valid_state(R)) return bad_input_star();
    const double cl = sound_speed(L, gas);
    const double cr = sound_speed(R, gas);
    const bool vac_l = is_vacuum(L);
    const bool vac_r = is_vacuum(R);
    // Vacuum (Toro 2009 sec. 4.6, numerics.md 4.9.1): fronts u_L + G4 c_L and u_R - G4 c_R.
    if (vac_l && vac_r) return {0.0, 0.0, true, kStatusVacuum};
    if (vac_r) return {0.0, L.v + gas.g4 * cl, true, kStatusVacuum};
    if (vac_l) return {0.0, R.v - gas.g4 * cr, true, kStatusVacuum};
    if (R.v - L.v >= gas.g4 * (cl + cr)) {  // generated vacuum, Toro 2009 eq. 4.40
      const double front_l = L.v + gas.g4 * cl;
      const double front_r = R.v - gas.g4 * cr;
      const double s = front_l >= 0.0 ? front_l : (front_r <= 0.0 ? front_r : 0.0);
      return {0.0, s, true, kStatusVacuum};
    }

    int status = kStatusOk;
    double p = initial_guess(L, R, cl, cr, gas);
    double lo = 0.0;  // F(lo) < 0 (F(0) = du - G4 (c_L + c_R) < 0 without vacuum)
    double hi = std::numeric_limits<double>::infinity();  // F(hi) > 0 once found
    bool converged = false;
    for (int it = 0; it < kMaxNewton; ++it) {
      const PressureFunction F = pressure_function(p, L, R, gas);
      if (F.f == 0.0) {
        converged = true;
        break;
      }
      if (F.f < 0.0) {
        lo = std::max(lo, p);
      } else {
        hi = std::min(hi, p);
      }
      double p_new = p - F.f / F.df;        // Newton, Toro 2009 eq. 4.44
      if (!(p_new >= lo && p_new <= hi)) {  // (p_new == p at round-off: converged below)
        p_new = std::isfinite(hi) ? 0.5 * (lo + hi) : 2.0 * p;
      }
      const double change = 2.0 * std::abs(p_new - p) / (p_new + p);  // Toro 2009 eq. 4.46
      p = p_new;
      if (change < kTolerance) {
        converged = true;
        break;
      }
    }
    if (!converged) {
      status |= kStatusBisection;
      p = bisect(L, R, gas, lo, hi, converged);
      if (!converged) status |= kStatusNotConverged;
    }
    const double fl = side_function(p, L, cl, gas).f;
    const double fr = side_function(p, R, cr, gas).f;
    const double s = 0.5 * (L.v + R.v) + 0.5 * (fr - fl);  // Toro 2009 eq. 4.9
    return {p, s, false, status};
  }

  /// Primitive state of the exact solution at xi = x / t (Toro 2009 sec. 4.5 and 4.6);
  /// `star` must come from solve(L, R, gas). In a vacuum rho = v = P = 0.
  static PrimitiveState sample(const PrimitiveState& L, const PrimitiveState& R,
                               const StarState& star, const GasLaw& gas, double xi) {
    const double cl = sound_speed(L, gas);
    const double cr = sound_speed(R, gas);
    const PrimitiveState vacuum{0.0, 0.0, 0.0};
    if (star.vacuum) {
      // Rarefactions into vacuum (Toro 2009 eqs. 4.77-4.83): the gas ends at u_L + G4 c_L on
      // the left and u_R - G4 c_R on the right; between them (or beyond a vacuum side) vacuum.
      const bool vac_l = is_vacuum(L);
      const bool vac_r = is_vacuum(R);
      if (!vac_l && xi < L.v + gas.g4 * cl) {
        return xi <= L.v - cl ? L : left_fan(L, cl, gas, xi);
      }
      if (!vac_r && xi > R.v - gas.g4 * cr) {
        return xi >= R.v + cr ? R : right_fan(R, cr, gas, xi);
      }
      return vacuum;
    }
    const double ps = star.P;
    if (xi <= star.S) {  // left of the contact
      if (ps > L.P) {    // left shock, Toro 2009 eqs. 4.50-4.52
        const double r = ps / L.P;
        const double s_shock = L.v - cl * std::sqrt(gas.g2 * r + gas.g1);
        if (xi <= s_shock) return L;
        return {L.rho * (r + gas.g6) / (gas.g6 * r + 1.0), star.S, ps};
      }
      const double c_star = cl * std::pow(ps / L.P, gas.g1);  // left rarefaction, eqs. 4.53-4.56
      if (xi <= L.v - cl) return L;
      if (xi > star.S - c_star) return {L.rho * std::pow(ps / L.P, 1.0 / gas.gamma), star.S, ps};
      return left_fan(L, cl, gas, xi);
    }
    if (ps > R.P) {  // right shock, Toro 2009 eqs. 4.57-4.59
      const double r = ps / R.P;
      const double s_shock = R.v + cr * std::sqrt(gas.g2 * r + gas.g1);
      if (xi >= s_shock) return R;
      return {R.rho * (r + gas.g6) / (gas.g6 * r + 1.0), star.S, ps};
    }
    const double c_star = cr * std::pow(ps / R.P, gas.g1);  // right rarefaction, eqs. 4.60-4.63
    if (xi >= R.v + cr) return R;
    if (xi < star.S + c_star) return {R.rho * std::pow(ps / R.P, 1.0 / gas.gamma), star.S, ps};
    return right_fan(R, cr, gas, xi);
  }

  /// Solution at xi, solving the problem first.
  static PrimitiveState sample(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas,
                               double xi) {
    return sample(L, R, solve(L, R, gas), gas, xi);
  }

  /// Godunov flux: physical flux of the exact solution at xi = 0 (Toro 2009 sec. 6.3).
  static FaceFlux flux(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas) {
    const StarState star = solve(L, R, gas);
    if (star.status & kStatusBadInput) return nan_flux();
    return physical_flux(sample(L, R, star, gas, 0.0), gas);
  }

 private:
  /// Inside the left rarefaction fan (Toro 2009 eq. 4.56).
  static PrimitiveState left_fan(const PrimitiveState& L, double cl, const GasLaw& gas, double xi) {
    const double base = std::max(gas.g5 + gas.g6 / cl * (L.v - xi), 0.0);
    return {L.rho * std::pow(base, gas.g4), gas.g5 * (cl + 0.5 * (gas.gamma - 1.0) * L.v + xi),
            L.P * std::pow(base, gas.g4 * gas.gamma)};
  }

  /// Inside the right rarefaction fan (Toro 2009 eq. 4.63).
  static PrimitiveState right_fan(const PrimitiveState& R, double cr, const GasLaw& gas,
                                  double xi) {
    const double base = std::max(gas.g5 - gas.g6 / cr * (R.v - xi), 0.0);
    return {R.rho * std::pow(base, gas.g4), gas.g5 * (-cr + 0.5 * (gas.gamma - 1.0) * R.v + xi),
            R.P * std::pow(base, gas.g4 * gas.gamma)};
  }

  /// Log-bisection of F on [lo, hi] after finding F(hi) > 0 by doubling (fall-back only).
  static double bisect(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas,
                       double lo, double hi, bool& converged) {
    converged = false;
    if (!std::isfinite(hi)) {
      hi = std::max({lo, L.P, R.P});
      for (int k = 0; k < 2100 && pressure_function(hi, L, R, gas).f < 0.0; ++k) hi *= 2.0;
    }
    if (!(lo > 0.0)) lo = std::numeric_limits<double>::min();
    for (int k = 0; k < kMaxBisection; ++k) {
      const double mid = std::sqrt(lo) * std::sqrt(hi);
      if (pressure_function(mid, L, R, gas).f < 0.0) {
        lo = mid;
      } else {
        hi = mid;
      }
      if (hi - lo <= kTolerance * 0.5 * (hi + lo)) {
        converged = true;
        break;
      }
    }
    return 0.5 * (lo + hi);
  }
};

}  // namespace gadfly::hydro::riemann
