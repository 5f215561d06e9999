/// @file mfm_pair.hpp  One MFM pair interaction (numerics.md 4.4-4.11): effective face,
/// reconstruction to the midpoint face with the two-stage limiter, boost to the face frame,
/// Riemann problem, MFM flux (face moving with the contact: no mass flux), de-boost and GIZMO's
/// face-level entropic switch. Pure and header-only: the flux loop and the unit tests call it.
///
/// The result is the rate of change of momentum and total energy of side i; side j receives
/// exactly the opposite (H15 eq. 23), which is what makes every exchange conservative.
#pragma once

#include <algorithm>
#include <cmath>

#include "gadfly/base/types.hpp"
#include "gadfly/hydro/limiters/limiter_types.hpp"
#include "gadfly/hydro/mfm/gradient_matrix.hpp"
#include "gadfly/hydro/riemann/solver_chain.hpp"
#include "gadfly/time/pair_schedule.hpp"

namespace gadfly::hydro::mfm {

/// What a pair needs of one particle (primitive state at the sync time: predicted if
/// inactive, numerics.md 5.3).
struct MfmSide {
  Vec3 pos, vel;
  double radius;  ///< kernel support H (the import/export engine reads .radius)
  double mass, rho, P, c;
  double V;       ///< effective volume m / rho = 1 / omega (numerics.md 4.2)
  double f_grad;  ///< grad-h factor (entropic switch, numerics.md 4.11)
  double n_cond, fce;
  double norm, dnorm;  ///< C_D / H^D and C_D / H^(D+1)
  Sym3 B;
  Vec3 grad_rho, grad_p;
  Mat3 grad_vel;
  ParticleId id;
  time::StepSchedule sched;
  int rank = 0;            ///< home rank of the query (flux loop: neighbour lists)
  std::uint32_t slot = 0;  ///< position in that rank's active list
};

/// Counters of every safeguard of the pair code (never silent: reduced and reported).
struct PairCounters {
  riemann::ChainCounters chain;
  std::uint64_t pairs = 0;
  std::uint64_t sph_faces = 0;          ///< matrix face invalid: SPH-like face (numerics.md 4.4)
  std::uint64_t first_order_faces = 0;  ///< FCE > 1: piecewise-constant states (numerics.md 4.7)
  std::uint64_t adiabatic_faces = 0;    ///< entropic switch chose the adiabatic energy flux
  std::uint64_t primary_fallbacks = 0;  ///< the configured solver failed: GIZMO chain used
  std::uint64_t zero_faces = 0;         ///< |A_ij| = 0: no flux
  void merge(const PairCounters& o) {
    chain.merge(o.chain);
    pairs += o.pairs;
    sph_faces += o.sph_faces;
    first_order_faces += o.first_order_faces;
    adiabatic_faces += o.adiabatic_faces;
    primary_fallbacks += o.primary_fallbacks;
    zero_faces += o.zero_faces;
  }
};

/// Settings of the pair code.
struct PairSettings {
  double gamma = 5.0 / 3.0;
  limiters::FaceLimiterParams face;
  /// Face-level entropic switch (numerics.md 4.11): 0 off, 1 GIZMO's (the Riemann energy flux
  /// kept on a sub-sonic face where it heats the colder side, or cools it less than the
  /// adiabatic flux), 2 the adiabatic flux on every sub-sonic face (no Riemann heat exchange).
  int entropic_switch = 1;
  double eps_big = 0.5;  ///< |S*| / min(c) below which the face is a candidate
  double eps_small = 1e-3;
  bool gizmo_vacuum_check = true;
  /// Comoving runs: H a, so that the signal speed sees the total relative velocity, peculiar +
  /// H a x_ij (numerics.md 7.4); 0 otherwise. The sides' states are physical and peculiar.
  double hubble_flow = 0;
};

/// Rates of side i; side j gets -dp_dt, -dE_dt.
struct PairFlux {
  Vec3 dp_dt{0, 0, 0};
  double dE_dt = 0;
  double vsig = 0;      ///< c_i + c_j - min(0, v_ij . x_ij / r) (numerics.md 4.10; v total)
  bool failed = false;  ///< the Riemann chain failed: the caller aborts with a dump
  riemann::StarState star{0, 0, false, 0};
};

/// P*, S* from the configured solver; if it fails, GIZMO's chain with its retries (counted).
template <class Solver>
riemann::StarState star_state(const riemann::PrimitiveState& L, const riemann::PrimitiveState& R,
                              const riemann::PrimitiveState& L1, const riemann::PrimitiveState& R1,
                              const riemann::GasLaw& gas, const riemann::ChainSettings& cs,
                              PairCounters& count) {
  using riemann::SolverChain;
  if constexpr (std::is_same_v<Solver, SolverChain>) {
    return SolverChain::solve_with_retries(L, R, L1, R1, gas, cs, count.chain);
  } else {
    riemann::StarState s = Solver::solve(L, R, gas);
    const bool bad = !std::isfinite(s.P) || !std::isfinite(s.S) || s.P < 0 ||
                     (s.status & (riemann::kStatusNotConverged | riemann::kStatusBadInput |
                                  riemann::kStatusDegenerate)) ||
                     s.P > 1.4 * cs.p_lim;
    if (!bad) return s;
    ++count.primary_fallbacks;
    return SolverChain::solve_with_retries(L, R, L1, R1, gas, cs, count.chain);
  }
}

/// The pair flux of sides a (= i) and b (= j) at separation dx = x_i - x_j, r = |dx| > 0.
template <int D, class Kernel, class Solver, class FaceLimiter>
PairFlux pair_flux(const MfmSide& a, const MfmSide& b, const Vec3& dx, double r,
                   const PairSettings& s, PairCounters& count) {
  PairFlux out;
  ++count.pairs;
  const Vec3 xji{-dx[0], -dx[1], -dx[2]};  // x_j - x_i
  double W_i = 0, W_j = 0, dW_i = 0, dW_j = 0, w, dw;
  if (r < a.radius) {
    Kernel::eval(r / a.radius, w, dw);
    W_i = a.norm * w;
    dW_i = a.dnorm * dw;
  }
  if (r < b.radius) {
    Kernel::eval(r / b.radius, w, dw);
    W_j = b.norm * w;
    dW_j = b.dnorm * dw;
  }
  const Vec3 vji{b.vel[0] - a.vel[0], b.vel[1] - a.vel[1], b.vel[2] - a.vel[2]};
  const double xv = xji[0] * vji[0] + xji[1] * vji[1] + xji[2] * vji[2];  // = x_ij . v_ij
  out.vsig = a.c + b.c - std::min(0.0, xv / r + s.hubble_flow * r);
  const Face face =
      face_area<D>(xji, r, a.V, b.V, W_i, W_j, dW_i, dW_j, a.B, b.B, a.n_cond, b.n_cond);
  if (face.sph_like) ++count.sph_faces;
  if (!(face.area > 0)) {
    ++count.zero_faces;
    return out;
  }
  Vec3 n{0, 0, 0};
  for (int k = 0; k < D; ++k) n[k] = face.A[k] / face.area;

  // Reconstruction to the midpoint face (numerics.md 4.7), limited per field (4.6.4).
  const bool first_order = 0.5 * (a.fce + b.fce) > 1.0;
  if (first_order) ++count.first_order_faces;
  auto reconstruct = [&](double phi_i, const Vec3& g_i, double phi_j, const Vec3& g_j,
                         double& face_i, double& face_j) {
    if (first_order) {
      face_i = phi_i;
      face_j = phi_j;
      return;
    }
    double di = 0, dj = 0;
    for (int k = 0; k < D; ++k) {
      di += g_i[k] * xji[k];
      dj += g_j[k] * xji[k];
    }
    face_i = phi_i + 0.5 * di;
    face_j = phi_j - 0.5 * dj;
    FaceLimiter::limit_pair(face_i, face_j, phi_i, phi_j, 0.5, s.face);
  };
  double rho_L, rho_R, P_L, P_R;
  reconstruct(a.rho, a.grad_rho, b.rho, b.grad_rho, rho_L, rho_R);
  reconstruct(a.P, a.grad_p, b.P, b.grad_p, P_L, P_R);
  // Velocities are reconstructed and limited in the face frame v_f = (v_i + v_j) / 2 (midpoint
  // face, H15 eq. 21): the sign-preserving bounds of the face limiter then see only the
  // relative velocity, so a bulk motion changes nothing (Galilean invariance).
  double vf_n = 0, uL = 0, uR = 0;
  for (int k = 0; k < D; ++k) {
    const double vf = 0.5 * (a.vel[k] + b.vel[k]);
    double wL, wR;
    reconstruct(a.vel[k] - vf, a.grad_vel[k], b.vel[k] - vf, b.grad_vel[k], wL, wR);
    vf_n += vf * n[k];
    uL += wL * n[k];
    uR += wR * n[k];
  }
  const riemann::GasLaw gas(s.gamma);
  const riemann::PrimitiveState L{rho_L, uL, P_L}, R{rho_R, uR, P_R};
  const double u1L = (a.vel[0] - 0.5 * (a.vel[0] + b.vel[0])) * n[0] +
                     (D > 1 ? (a.vel[1] - 0.5 * (a.vel[1] + b.vel[1])) * n[1] : 0.0) +
                     (D > 2 ? (a.vel[2] - 0.5 * (a.vel[2] + b.vel[2])) * n[2] : 0.0);
  const riemann::PrimitiveState L1{a.rho, u1L, a.P}, R1{b.rho, -u1L, b.P};
  // Physical bound on P* (numerics.md 4.9.4): approach speed from both definitions.
  const double v_app = std::max({0.0, -xv / r, -(uR - uL)});
  riemann::ChainSettings cs;
  cs.p_lim = riemann::pressure_upper_bound(a.rho, a.P, b.rho, b.P, v_app, first_order);
  cs.gizmo_vacuum_check = s.gizmo_vacuum_check;
  out.star = star_state<Solver>(L, R, L1, R1, gas, cs, count);
  if (out.star.status & riemann::kStatusFailed) {
    out.failed = true;
    return out;
  }
  const double Ps = out.star.P, Ss = out.star.S;
  // MFM flux, de-boosted (numerics.md 4.10): F_p = P* n, F_E = P* (S* + v_f . n).
  const double AP = face.area * Ps;
  for (int k = 0; k < D; ++k) out.dp_dt[k] = -AP * n[k];
  out.dE_dt = -AP * (Ss + vf_n);

  // GIZMO face-level entropic switch (numerics.md 4.11): on sub-sonic faces replace the
  // energy flux by the adiabatic (SPH-like, still antisymmetric) form when the Riemann flux
  // would cool the colder side more than adiabatic compression.
  if (s.entropic_switch != 0) {
    const double cmin = std::min(a.c, b.c);
    const double sigma = cmin > 0 ? std::abs(Ss) / cmin : 0.0;
    if (sigma < s.eps_big || first_order) {
      bool adiabatic = true;
      const double danger2 = kNCondDanger * kNCondDanger;
      const double nc2 = a.n_cond * a.n_cond + b.n_cond * b.n_cond;
      double vi_n = 0, vj_n = 0;
      for (int k = 0; k < D; ++k) {
        vi_n += a.vel[k] * n[k];
        vj_n += b.vel[k] * n[k];
      }
      // Pi^V_K = P* V_K^2 f_K dW_K (x_ij . v_ij) / r
      const double piV_i = Ps * a.V * a.V * a.f_grad * dW_i * xv / r;
      const double piV_j = Ps * b.V * b.V * b.f_grad * dW_j * xv / r;
      const double dE_ad = 0.5 * (piV_i - piV_j) - 0.5 * AP * (vi_n + vj_n);
      const double tri = a.P / a.rho, trj = b.P / b.rho;
      // GIZMO's switch (1) lets the Riemann flux through where it moves heat from the hotter
      // to the colder side; 2 never does (in a noisy stratified gas that rectified exchange is a
      // heat conduction of first order in H: docs/validation.md, the NFW sphere).
      if (s.entropic_switch == 1 && sigma > s.eps_small && nc2 < danger2 && tri != trj) {
        // q^X of the colder side k (thermal gain) for X = Riemann, adiabatic.
        const bool i_cold = tri < trj;
        const double q_rs = i_cold ? out.dE_dt + AP * vi_n : -out.dE_dt - AP * vj_n;
        const double q_ad = i_cold ? dE_ad + AP * vi_n : -dE_ad - AP * vj_n;
        if (q_rs > 0 || q_rs > q_ad) adiabatic = false;
      }
      if (adiabatic) {
        out.dE_dt = dE_ad;
        ++count.adiabatic_faces;
      }
    }
  }
  return out;
}

}  // namespace gadfly::hydro::mfm
