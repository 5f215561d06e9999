// The SPH scheme: entropy formulation with grad-h terms (Springel & Hernquist 2002, number-
// density constraint of Hopkins 2013), Monaghan (1997) signal-velocity viscosity with the
// Balsara (1995) switch, Price (2008) artificial conduction with GIZMO's pressure-jump signal
// speed (numerics.md 3.1-3.4), evaluated once per pair and applied to both particles.
#include "gadfly/hydro/sph/sph_force.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <type_traits>

#include "gadfly/hydro/eos.hpp"
#include "gadfly/hydro/pair_loop.hpp"
#include "gadfly/kernels/kernels.hpp"
#include "gadfly/time/pair_schedule.hpp"
#include "gadfly/time/timeline.hpp"

namespace gadfly::hydro::sph {
namespace {

using Kernel = kernels::DefaultKernel<kDim>;

// What a pair needs of one side.
struct Side {
  Vec3 pos, vel;
  double radius;  // the kernel support H (the import/export engine reads .radius)
  double mass, rho, pressure, c, omega, zeta, balsara, alpha, entropy;
  double dnorm;    // C_D / H^(D+1), so that dW/dr = dnorm w'(q)
  double rho_pow;  // rho^(1 - gamma), converts du to dA
  double p_rho2;   // P / rho^2
  ParticleId id;
  time::StepSchedule sched;
};

Side side_of(const particles::ParticleStore& p, std::size_t i, double gamma, double inv_a3) {
  Side s;
  s.pos = p.pos[i];
  s.vel = p.vel_pred[i];
  s.radius = p.hsml[i];
  s.mass = p.mass[i];
  s.rho = p.rho[i];
  s.pressure = p.pressure[i];
  s.c = p.sound_speed[i];
  s.omega = p.omega[i];
  // zeta_i = -f_i H_i / (D omega_i) d rho_i / d H_i with omega_i = N_i / (V_D H^D)
  // (numerics.md 2.4, Hopkins 2013); f_ij = 1 + zeta_i / m_j.
  const double omega_i = p.num_ngb[i] / (kernels::kUnitBallVolume<kDim> * std::pow(s.radius, kDim));
  s.zeta = -p.omega[i] * s.radius / (kDim * omega_i) * p.drho_dh[i];
  s.balsara = p.balsara[i];
  s.alpha = p.alpha[i];
  s.entropy = p.thermal_pred[i];
  s.id = p.id[i];
  s.sched = time::schedule_of(p, i);
  s.dnorm = Kernel::kNorm / std::pow(s.radius, kDim + 1);
  s.rho_pow = std::pow(s.rho * inv_a3, 1 - gamma);  // of the physical density (7.3)
  s.p_rho2 = s.pressure / (s.rho * s.rho);
  return s;
}

// A side with its velocity gradient, for the reconstructed viscosity (ViscosityReconstruction).
struct SideWithGradient : Side {
  Mat3 grad_v;
};

// The approach speed the viscosity sees, w = v_ij . x_hat < 0 (numerics.md 3.2), less what the
// two velocity gradients explain: the linearly reconstructed jump at the pair's midpoint,
// w - phi (g_i + g_j) / 2 with g_k = x_hat . (grad v_k) x_ij, limited by van Leer's phi =
// 4 g_i g_j / (g_i + g_j)^2 (1 where the gradients agree, 0 where they disagree in sign)
// after Rosswog (2015, MNRAS 448, 3628) and Frontiere et al. (2017, JCP 332, 160). A linear
// velocity field, such as a homologous collapse, gives 0: no viscosity; a shock, where the
// two sides' gradients differ, keeps most of it. Never more than w, never the other sign.
// Comoving: the jumps of w are made physical and total, g / a + H a r (numerics.md 7.3).
inline double reconstructed_approach(const SideWithGradient& a, const SideWithGradient& b,
                                     const Vec3& dx, double r, double w, double inv_a,
                                     double hubble_a) {
  double gi = 0, gj = 0;
  for (int k = 0; k < kDim; ++k) {
    double ak = 0, bk = 0;
    for (int l = 0; l < kDim; ++l) {
      ak += a.grad_v[k][l] * dx[l];
      bk += b.grad_v[k][l] * dx[l];
    }
    gi += dx[k] * ak;
    gj += dx[k] * bk;
  }
  gi = gi / r * inv_a + hubble_a * r;
  gj = gj / r * inv_a + hubble_a * r;
  const double sum = gi + gj;
  const double phi = gi * gj > 0 ? 4 * gi * gj / (sum * sum) : 0.0;
  return std::min(0.0, std::max(w, w - 0.5 * phi * sum));
}

// Rates of one pair: acceleration of i (a_j = -a_i m_i / m_j), entropy rates of both sides.
struct PairRates {
  Vec3 acc_i{0, 0, 0};
  double dA_i = 0, dA_j = 0;
  double vsig = 0;
};

// Comoving SPH (numerics.md 7.3, GADGET-2): with the store's P_c = a^3 P and comoving rho_c, H
// and x, the pressure term is dw/dt itself. The viscosity sees the physical total pair velocity
// w_ij / a + H a x_ij; Pi with rho_c and the comoving kernel gradient is then dw/dt too, and
// its heating (and the conduction) per unit physical time carry 1 / a. a = 1, H = 0: unchanged.
struct Frame {
  double inv_a = 1;     // 1 / a
  double hubble_a = 0;  // H a
};

// kSwitch: 0 constant alpha, 1 Balsara (1995), 2 Cullen & Dehnen (2010) alpha per particle.
template <int kSwitch, bool kConduction, class S>
PairRates pair_rates(const S& a, const S& b, const Vec3& dx, double r, const SphSettings& s,
                     const Frame& fr) {
  PairRates out;
  double w, dw;
  double dWi = 0, dWj = 0;
  if (r < a.radius) {
    Kernel::eval(r / a.radius, w, dw);
    dWi = a.dnorm * dw;
  }
  if (r < b.radius) {
    Kernel::eval(r / b.radius, w, dw);
    dWj = b.dnorm * dw;
  }
  const double dWbar = 0.5 * (dWi + dWj);  // d W_bar / d r < 0
  const Vec3 vij{(a.vel[0] - b.vel[0]) * fr.inv_a + fr.hubble_a * dx[0],
                 (a.vel[1] - b.vel[1]) * fr.inv_a + fr.hubble_a * dx[1],
                 (a.vel[2] - b.vel[2]) * fr.inv_a + fr.hubble_a * dx[2]};
  const double xv = dx[0] * vij[0] + dx[1] * vij[1] + dx[2] * vij[2];
  const double wij = xv < 0 ? xv / r : 0.0;  // numerics.md 3.2
  out.vsig = a.c + b.c - 3 * wij;
  double visc = 0;
  const double alpha = kSwitch == 2 ? 0.5 * (a.alpha + b.alpha) : s.alpha_visc;
  if (wij < 0) {
    const double fb = kSwitch == 1 ? 0.5 * (a.balsara + b.balsara) : 1.0;
    double w_visc = wij, vsig_visc = out.vsig;  // the time step keeps the full signal speed
    if constexpr (std::is_same_v<S, SideWithGradient>) {
      w_visc = reconstructed_approach(a, b, dx, r, wij, fr.inv_a, fr.hubble_a);
      vsig_visc = a.c + b.c - 3 * w_visc;
    }
    visc = -0.5 * alpha * vsig_visc * w_visc / (0.5 * (a.rho + b.rho)) * fb;  // Pi_ij >= 0
  }
  const double fij = 1 + a.zeta / b.mass, fji = 1 + b.zeta / a.mass;
  // dv_i/dt = -m_j [f_ij P_i/rho_i^2 dW_i + f_ji P_j/rho_j^2 dW_j + Pi dW_bar] x_hat (eq. 3.1)
  const double scal = -b.mass * (fij * a.p_rho2 * dWi + fji * b.p_rho2 * dWj + visc * dWbar) / r;
  for (int d = 0; d < 3; ++d) out.acc_i[d] = scal * dx[d];
  // Viscous heating, half to each side: dA_i/dt = (gamma-1)/(2 rho_i^(gamma-1)) m_j Pi v.dW.
  const double heat = 0.5 * visc * dWbar * xv / r * fr.inv_a;  // >= 0 per unit partner mass
  const double gm1 = s.gamma - 1;
  out.dA_i = gm1 * a.rho_pow * b.mass * heat;
  out.dA_j = gm1 * b.rho_pow * a.mass * heat;
  if constexpr (kConduction) {
    // du_i/dt = m_j/rho_bar alpha_u v_u (u_i - u_j) dW_bar (Price 2008; numerics.md 3.4 (c)).
    const double psum = a.pressure + b.pressure;
    if (psum > 0) {
      const double vu = out.vsig * std::fabs(a.pressure - b.pressure) / psum;
      const double ui = a.pressure / (gm1 * a.rho), uj = b.pressure / (gm1 * b.rho);
      const double k =
          s.alpha_cond * alpha * vu * (ui - uj) * dWbar / (0.5 * (a.rho + b.rho)) * fr.inv_a;
      out.dA_i += gm1 * a.rho_pow * b.mass * k;
      out.dA_j -= gm1 * b.rho_pow * a.mass * k;
    }
  }
  return out;
}

// Impulses of one query against the local particles (and those applied to them).
struct ForceResult {
  Vec3 dv{0, 0, 0}, dv_prepaid{0, 0, 0}, acc{0, 0, 0};
  double dA = 0, dA_prepaid = 0, dAdt = 0, vsig = 0;
  long long pairs = 0;
  void add(const ForceResult& o) {
    for (int d = 0; d < 3; ++d) {
      dv[d] += o.dv[d];
      dv_prepaid[d] += o.dv_prepaid[d];
      acc[d] += o.acc[d];
    }
    dA += o.dA;
    dA_prepaid += o.dA_prepaid;
    dAdt += o.dAdt;
    vsig = std::max(vsig, o.vsig);
    pairs += o.pairs;
  }
};

// What a pair gives its partner j, applied after the pair's wave (for_each_active_pair).
struct PartnerShare {
  Vec3 dv{0, 0, 0}, dv_prepaid{0, 0, 0}, acc{0, 0, 0};  // subtracted from j's
  double dA = 0, dA_prepaid = 0, dAdt = 0, vsig = 0;
  bool active = false;  // j active: its rate estimates take acc, dAdt and vsig
};

template <int kSwitch, bool kConduction, bool kReconstruct>
ForceStats force_loop(const mpi::Communicator& comm, const Box& box, particles::ParticleStore& p,
                      const std::vector<std::size_t>& active, const SphSettings& s,
                      const SyncPoint& sp) {
  ForceStats stats;
  const std::size_t n_gas = p.n_gas();
  const GasTree gas = GasTree::make(comm, box, p);
  const auto t1 = std::chrono::steady_clock::now();
  stats.tree_seconds = gas.seconds;

  // Accumulators of the active particles start from zero (prepaid_vel: the run, for every
  // type, before any force); inactive ones keep their estimates.
  for (std::size_t i : active) {
    p.acc_hydro[i] = {0, 0, 0};
    p.dthermal_dt[i] = 0;
    p.prepaid_thermal[i] = 0;
    p.vsig_max[i] = 2 * p.sound_speed[i];
  }
  const double half_tick = 0.5 * sp.tick;
  const Frame frame{sp.cosmo.inv_a(), sp.cosmo.hubble_a()};
  // Per-particle parts of the pair terms, once per evaluation instead of once per pair.
  using SideT = std::conditional_t<kReconstruct, SideWithGradient, Side>;
  std::vector<SideT> sides(n_gas);
#pragma omp parallel for schedule(static)
  for (std::size_t j = 0; j < n_gas; ++j) {
    static_cast<Side&>(sides[j]) = side_of(p, j, s.gamma, sp.cosmo.inv_a3());
    if constexpr (kReconstruct) sides[j].grad_v = p.grad_vel[j];
  }
  for_each_active_pair<SideT, ForceResult, PartnerShare>(
      comm, gas, box, p, active, sp, s.wake, [&](std::size_t i) { return sides[i]; },
      [&](const SideT&, auto&& search, auto&& f) { search(f); },
      [&](const SideT& a, std::size_t j, bool j_active, const Vec3& dx, double r2, ForceResult& res,
          PartnerShare& share, int) {
        const SideT& b = sides[j];
        const double r = std::sqrt(r2);
        const PairRates pr = pair_rates<kSwitch, kConduction>(a, b, dx, r, s, frame);
        const time::PairWeight w = time::pair_weight(a.sched, b.sched, sp.now);
        const double wt = w.weight2 * half_tick, wp = w.prepaid2 * half_tick;
        const double mratio = a.mass / b.mass;
        for (int d = 0; d < 3; ++d) {
          res.dv[d] += pr.acc_i[d] * wt;
          res.dv_prepaid[d] += pr.acc_i[d] * wp;
          res.acc[d] += pr.acc_i[d];
          share.dv[d] = pr.acc_i[d] * mratio * wt;
          share.dv_prepaid[d] = pr.acc_i[d] * mratio * wp;
        }
        res.dA += pr.dA_i * wt;
        res.dA_prepaid += pr.dA_i * wp;
        res.dAdt += pr.dA_i;
        res.vsig = std::max(res.vsig, pr.vsig);
        ++res.pairs;
        share.dA = pr.dA_j * wt;
        share.dA_prepaid = pr.dA_j * wp;
        share.active = j_active;
        if (j_active) {  // estimates for the prediction are kept for active particles only
          for (int d = 0; d < 3; ++d) share.acc[d] = pr.acc_i[d] * mratio;
          share.dAdt = pr.dA_j;
          share.vsig = pr.vsig;
        }
        return pr.vsig;
      },
      [&](std::size_t j, const PartnerShare& share) {
        for (int d = 0; d < 3; ++d) {
          p.vel[j][d] -= share.dv[d];
          p.prepaid_vel[j][d] -= share.dv_prepaid[d];
        }
        p.thermal[j] += share.dA;
        p.prepaid_thermal[j] += share.dA_prepaid;
        if (share.active) {
          for (int d = 0; d < 3; ++d) p.acc_hydro[j][d] -= share.acc[d];
          p.dthermal_dt[j] += share.dAdt;
          p.vsig_max[j] = std::max(p.vsig_max[j], share.vsig);
        }
      },
      [&](std::size_t i, const ForceResult& r) {
        for (int d = 0; d < 3; ++d) {
          p.vel[i][d] += r.dv[d];
          p.prepaid_vel[i][d] += r.dv_prepaid[d];
          p.acc_hydro[i][d] += r.acc[d];
        }
        p.thermal[i] += r.dA;
        p.prepaid_thermal[i] += r.dA_prepaid;
        p.dthermal_dt[i] += r.dAdt;
        p.vsig_max[i] = std::max(p.vsig_max[i], r.vsig);
        stats.pairs += r.pairs;
      });
  stats.loop_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  return stats;
}

template <bool kReconstruct>
ForceStats dispatch_switch(const mpi::Communicator& comm, const Box& box,
                           particles::ParticleStore& p, const std::vector<std::size_t>& active,
                           const SphSettings& s, const SyncPoint& sp, bool cond) {
  switch (s.viscosity_switch) {
    case 1:
      return cond ? force_loop<1, true, kReconstruct>(comm, box, p, active, s, sp)
                  : force_loop<1, false, kReconstruct>(comm, box, p, active, s, sp);
    case 2:
      return cond ? force_loop<2, true, kReconstruct>(comm, box, p, active, s, sp)
                  : force_loop<2, false, kReconstruct>(comm, box, p, active, s, sp);
    default:
      return cond ? force_loop<0, true, kReconstruct>(comm, box, p, active, s, sp)
                  : force_loop<0, false, kReconstruct>(comm, box, p, active, s, sp);
  }
}

}  // namespace

SphSettings read_sph_settings(const params::ParameterSet& p) {
  SphSettings s;
  s.gamma = p.get_double("GammaAdiabatic");
  s.alpha_visc = p.get_double("ArtBulkViscConst");
  s.viscosity_switch = static_cast<int>(p.get_int("ViscositySwitch"));
  s.alpha_max = p.get_double("ViscosityAlphaMax");
  s.alpha_min = p.get_double("ViscosityAlphaMin");
  s.decay_length = p.get_double("ViscosityDecayLength");
  s.alpha_cond = p.get_double("ArtCondConstant");
  s.reconstruct_viscosity = p.get_int("ViscosityReconstruction") != 0;
  s.wake.wake_factor = p.get_double("WakeUpFactor");
  s.wake.max_bin_delta = static_cast<int>(p.get_int("TimeBinNeighbourMaxDelta"));
  return s;
}

void init_entropy(particles::ParticleStore& p, const std::vector<std::size_t>& gas, double gamma,
                  const Expansion& e) {
  const IdealGas eos{gamma};
  const double ia3 = e.inv_a3();
  for (std::size_t i : gas) {
    p.thermal[i] = eos.entropy_from_u(p.rho[i] * ia3, p.u[i]);
    p.thermal_pred[i] = p.thermal[i];
  }
  update_pressure(p, gas, gamma, e);
}

void update_pressure(particles::ParticleStore& p, const std::vector<std::size_t>& gas, double gamma,
                     const Expansion& e) {
  const IdealGas eos{gamma};
  const double a3 = e.a * e.a * e.a, ia3 = e.inv_a3(), ia2 = e.inv_a() * e.inv_a();
  for (std::size_t i : gas) {
    p.pressure[i] = a3 * eos.pressure_from_entropy(p.rho[i] * ia3, p.thermal_pred[i]);
    p.sound_speed[i] = eos.sound_speed(p.rho[i], p.pressure[i]);
    // Balsara (1995) switch with the regulariser 1e-4 c/H (numerics.md 3.2).
    const double div = std::fabs(p.div_v[i] * ia2 + 3 * e.hubble);
    const Vec3& w = p.curl_v[i];
    const double curl = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * ia2;
    p.balsara[i] = div / (div + curl + 1e-4 * p.sound_speed[i] / (p.hsml[i] * e.a));
  }
}

void update_viscosity_alpha(particles::ParticleStore& p, const std::vector<std::size_t>& active,
                            const std::vector<double>& dt, const SphSettings& s,
                            const Expansion& e) {
  const double ia2 = e.inv_a() * e.inv_a(), h3 = 3 * e.hubble;
  for (std::size_t k = 0; k < active.size(); ++k) {
    const std::size_t i = active[k];
    const double div = p.div_v[i] * ia2 + h3;  // physical (numerics.md 7.3)
    const double H = p.hsml[i] * e.a;
    // Shock indicator with the CD10 limiter xi (numerics.md 3.3 step 2). The shear term
    // tr(S S^T) needs the full velocity-gradient matrix, which the SPH density loop does not
    // estimate; |curl v|^2, its rotational counterpart, stands in for it (as in Balsara 1995).
    const double q = 2 * std::pow(1 - p.shock_r[i], 4) * div;
    const Vec3& w = p.curl_v[i];
    const double curl2 = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * ia2 * ia2;
    const double xi = q * q + curl2 > 0 ? q * q / (q * q + curl2) : 0.0;
    const double ddiv_dt = dt[k] > 0 ? (div - (p.div_v_prev[i] * ia2 + h3)) / dt[k] : 0.0;
    const double A = div < 0 ? xi * std::max(-ddiv_dt, 0.0) : 0.0;
    // v_sig,i = max_j [ (c_i + c_j)/2 - min(0, v_ij . x_ij) ], about half the pair signal speed.
    const double vsig = std::max(0.5 * p.vsig_max[i], p.sound_speed[i]);
    const double alpha_loc = s.alpha_max * H * H * A / (vsig * vsig + H * H * A);
    double& alpha = p.alpha[i];
    if (alpha < alpha_loc) {
      alpha = alpha_loc;
    } else {  // exponential decay, stable for any step (step 4)
      const double tau = H / (2 * s.decay_length * vsig);
      alpha = alpha_loc + (alpha - alpha_loc) * std::exp(-dt[k] / tau);
    }
    alpha = std::max(alpha, s.alpha_min);
  }
}

ForceStats compute_forces(const mpi::Communicator& comm, const Box& box,
                          particles::ParticleStore& p, const std::vector<std::size_t>& active,
                          const SphSettings& s, const SyncPoint& sp) {
  const bool cond = s.alpha_cond > 0;
  if (s.reconstruct_viscosity) return dispatch_switch<true>(comm, box, p, active, s, sp, cond);
  return dispatch_switch<false>(comm, box, p, active, s, sp, cond);
}

}  // namespace gadfly::hydro::sph
