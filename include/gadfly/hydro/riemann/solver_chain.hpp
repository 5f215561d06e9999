/// @file solver_chain.hpp  Default Riemann solver chain with counted fall-backs (numerics.md
/// 4.9.4-4.9.5, GIZMO order).
///
///  0. (option, default on for GIZMO compatibility, numerics.md 4.9.3 and 9.6) vacuum pre-check:
///     v_R - v_L > max(c_L, c_R) gives P* = kPressureFloor, S* = 0. It fires far below the exact
///     vacuum condition v_R - v_L >= G4 (c_L + c_R): Toro test 2 then gives 1e-56, not 0.00189.
///  1. HLLC with simple speeds (a); if bad, HLLC with Einfeldt speeds (b); if bad, PVRS (d).
///     "Bad" (numerics.md 4.9.4): P* not finite, a negative P* (clipped by the solver), a
///     degenerate or bad-input status, or P* > P_lim.
///  2. (Kurganov-Tadmor stage of GIZMO: not provided.)
///  3. The exact solver; bad if not converged or P* > 1.4 P_lim.
///  An accepted P* <= kPressureFloor is set to kPressureFloor with S* = 0.
///  4. solve_with_retries(): if stages 0-3 fail, rerun them on the first-order (unreconstructed)
///     states with P_lim scaled by 1.4, then with both velocities set to 0 (a pure pressure
///     problem) and P_lim scaled by 2; if that fails too, kStatusFailed is returned and the
///     caller aborts with a dump of the pair (no exceptions across MPI).
/// Every fall-back increments a ChainCounters field; the caller reduces and reports them.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "gadfly/hydro/riemann/exact.hpp"
#include "gadfly/hydro/riemann/hllc.hpp"
#include "gadfly/hydro/riemann/pvrs.hpp"
#include "gadfly/hydro/riemann/riemann_state.hpp"
#include "gadfly/hydro/riemann/wave_speeds.hpp"

namespace gadfly::hydro::riemann {

/// Counts of every fall-back and safeguard of the chain (add per rank, reduce, report).
struct ChainCounters {
  std::uint64_t calls = 0;                ///< solve() calls (retries included)
  std::uint64_t vacuum_precheck = 0;      ///< stage 0 fired (P* = floor, S* = 0)
  std::uint64_t hllc_simple_bad = 0;      ///< HLLC (a) bad -> HLLC (b)
  std::uint64_t hllc_einfeldt_bad = 0;    ///< HLLC (b) bad -> PVRS
  std::uint64_t pvrs_bad = 0;             ///< PVRS bad -> exact
  std::uint64_t exact_bad = 0;            ///< exact bad: the chain failed for these states
  std::uint64_t pressure_floor = 0;       ///< accepted P* <= floor set to floor, S* = 0
  std::uint64_t first_order_retry = 0;    ///< stage 4: retried with first-order states
  std::uint64_t zero_velocity_retry = 0;  ///< stage 4: retried with v_L = v_R = 0
  std::uint64_t failures = 0;             ///< stage 4 exhausted: kStatusFailed returned

  /// Adds the counts of `o` (e.g. from another thread).
  void merge(const ChainCounters& o) {
    calls += o.calls;
    vacuum_precheck += o.vacuum_precheck;
    hllc_simple_bad += o.hllc_simple_bad;
    hllc_einfeldt_bad += o.hllc_einfeldt_bad;
    pvrs_bad += o.pvrs_bad;
    exact_bad += o.exact_bad;
    pressure_floor += o.pressure_floor;
    first_order_retry += o.first_order_retry;
    zero_velocity_retry += o.zero_velocity_retry;
    failures += o.failures;
  }

  /// Number of fall-backs and safeguards of any kind (0 for a clean run).
  std::uint64_t fallbacks() const {
    return vacuum_precheck + hllc_simple_bad + hllc_einfeldt_bad + pvrs_bad + exact_bad +
           pressure_floor + first_order_retry + zero_velocity_retry + failures;
  }
};

/// Settings of the chain.
struct ChainSettings {
  static constexpr double kNoLimit = std::numeric_limits<double>::infinity();
  double p_lim = kNoLimit;         ///< physical upper bound on P* (pressure_upper_bound())
  bool gizmo_vacuum_check = true;  ///< stage 0 (GIZMO compatibility, numerics.md 9.6)
  double pressure_floor = 1e-56;   ///< GIZMO's floor on an accepted P*
};

/// Physical upper bound on P* (numerics.md 4.9.4, GIZMO): 1.1 max(P_i + rho_i v_app^2,
/// P_j + rho_j v_app^2), times 2 for MFV or a general EOS (`mfv_or_general_eos`); first-order
/// faces also at least max(P_i, P_j, 2 max(rho_i, rho_j) v_app^2). v_app >= 0 is the approach
/// speed of the pair.
inline double pressure_upper_bound(double rho_i, double p_i, double rho_j, double p_j, double v_app,
                                   bool first_order = false, bool mfv_or_general_eos = false) {
  const double v2 = v_app * v_app;
  double lim = 1.1 * std::max(p_i + rho_i * v2, p_j + rho_j * v2);
  if (mfv_or_general_eos) lim *= 2.0;
  if (first_order) lim = std::max({lim, p_i, p_j, 2.0 * std::max(rho_i, rho_j) * v2});
  return lim;
}

struct SolverChain {
  static constexpr const char* kName = "chain";

  /// Stages 0-3: P* and S* by HLLC (a) -> HLLC (b) -> PVRS -> exact, fall-backs counted.
  static StarState solve(const PrimitiveState& L, const PrimitiveState& R, const GasLaw& gas,
                         const ChainSettings& set, ChainCounters& count) {
    ++count.calls;
    if (!valid_state(L) || !valid_state(R)) {
      ++count.exact_bad;
      return {0.0, 0.0, false, kStatusBadInput | kStatusFailed};
    }
    if (set.gizmo_vacuum_check && R.v - L.v > std::max(sound_speed(L, gas), sound_speed(R, gas))) {
      ++count.vacuum_precheck;
      return {set.pressure_floor, 0.0, vacuum_problem(L, R, gas),
              kStatusVacuumPrecheck | kStatusPressureFloor};
    }
    StarState s = HllcRiemannT<SimpleWaveSpeeds>::solve(L, R, gas);
    if (!bad(s, set.p_lim)) return floored(s, set, count);
    ++count.hllc_simple_bad;
    s = HllcRiemannT<EinfeldtWaveSpeeds>::solve(L, R, gas);
    if (!bad(s, set.p_lim)) return floored(s, set, count);
    ++count.hllc_einfeldt_bad;
    s = PvrsRiemann::solve(L, R, gas);
    if (!bad(s, set.p_lim)) return floored(s, set, count);
    ++count.pvrs_bad;
    s = ExactRiemann::solve(L, R, gas);
    const bool exact_bad = !std::isfinite(s.P) || !std::isfinite(s.S) ||
                           (s.status & (kStatusNotConverged | kStatusBadInput)) ||
                           s.P > 1.4 * set.p_lim;
    if (!exact_bad) return floored(s, set, count);
    ++count.exact_bad;
    s.status |= kStatusFailed;
    return s;
  }

  /// Stages 0-4: solve(); on failure retry with the first-order states L1, R1 (P_lim x 1.4),
  /// then with L1, R1 at zero velocity (P_lim x 2); kStatusFailed if all fail.
  static StarState solve_with_retries(const PrimitiveState& L, const PrimitiveState& R,
                                      const PrimitiveState& L1, const PrimitiveState& R1,
                                      const GasLaw& gas, const ChainSettings& set,
                                      ChainCounters& count) {
    StarState s = solve(L, R, gas, set, count);
    if (!(s.status & kStatusFailed)) return s;
    ++count.first_order_retry;
    ChainSettings retry = set;
    retry.p_lim = 1.4 * set.p_lim;
    s = solve(L1, R1, gas, retry, count);
    if (!(s.status & kStatusFailed)) return s;
    ++count.zero_velocity_retry;
    retry.p_lim = 2.0 * set.p_lim;
    s = solve({L1.rho, 0.0, L1.P}, {R1.rho, 0.0, R1.P}, gas, retry, count);
    if (s.status & kStatusFailed) ++count.failures;
    return s;
  }

 private:
  /// numerics.md 4.9.4: negative (clipped), NaN, degenerate, bad input, or above the limit.
  static bool bad(const StarState& s, double p_lim) {
    return !std::isfinite(s.P) || !std::isfinite(s.S) ||
           (s.status & (kStatusPositivityClip | kStatusDegenerate | kStatusBadInput)) ||
           s.P > p_lim;
  }

  /// GIZMO floor: an accepted P* <= floor becomes floor with S* = 0 (counted).
  static StarState floored(StarState s, const ChainSettings& set, ChainCounters& count) {
    if (s.P <= set.pressure_floor) {
      ++count.pressure_floor;
      s.P = set.pressure_floor;
      s.S = 0.0;
      s.status |= kStatusPressureFloor;
    }
    return s;
  }
};

}  // namespace gadfly::hydro::riemann
