// MFM flux loop (numerics.md 4.7-4.11, 5.4-5.5): every pair with an active member is evaluated
// once per sync point; its exchange is applied to both particles, a remote partner on its own
// rank through the import/export engine, weighted by the pair interval of pair_schedule.hpp
// (mode C: the two KDK half-kicks of the pair, settled against the schedules as they stood, so
// a wake-up is never counted twice). Momentum and total energy are therefore exchanged
// antisymmetrically, to round-off, whatever the bins.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "gadfly/base/error.hpp"
#include "gadfly/base/threads.hpp"
#include "gadfly/hydro/mfm/mfm_config.hpp"
#include "gadfly/hydro/mfm/mfm_scheme.hpp"
#include "gadfly/hydro/pair_loop.hpp"
#include "gadfly/mpi/import_export.hpp"
#include "gadfly/time/timeline.hpp"
#include "gadfly/tree/octree.hpp"

namespace gadfly::hydro::mfm {
namespace {

constexpr int D = kDim;
using Kernel = BuildKernel;

// The side's state for the Riemann problem is physical (numerics.md 7.4): rho_c / a^3, P_c / a^3,
// peculiar w / a, and their gradients per unit comoving length alike, so that the reconstruction
// phi + grad phi . dx over comoving offsets gives physical face states. The geometry (H, V, B,
// the face) stays comoving; the loop scales the area by a^2. With a = 1 nothing changes.
MfmSide side_of(const particles::ParticleStore& p, std::size_t i, const Expansion& e) {
  const double ia = e.inv_a(), ia3 = e.inv_a3();
  MfmSide s;
  s.pos = p.pos[i];
  for (int d = 0; d < 3; ++d) s.vel[d] = p.vel_pred[i][d] * ia;
  s.radius = p.hsml[i];
  s.mass = p.mass[i];
  s.rho = p.rho[i] * ia3;
  s.P = p.pressure[i] * ia3;
  s.c = p.sound_speed[i];
  s.V = p.mass[i] / p.rho[i];
  s.f_grad = p.omega[i];
  s.n_cond = p.n_cond[i];
  s.fce = p.fce[i];
  s.norm = Kernel::kNorm / kernels::detail::ipow<D>(s.radius);
  s.dnorm = s.norm / s.radius;
  s.B = p.gradmat[i];
  for (int d = 0; d < 3; ++d) {
    s.grad_rho[d] = p.grad_rho[i][d] * ia3;
    s.grad_p[d] = p.grad_p[i][d] * ia3;
    for (int k = 0; k < 3; ++k) s.grad_vel[d][k] = p.grad_vel[i][d][k] * ia;
  }
  s.id = p.id[i];
  s.sched = time::schedule_of(p, i);
  return s;
}

// What a pair gives its partner j, applied after the pair's wave (for_each_active_pair).
struct PartnerShare {
  Vec3 dp{0, 0, 0}, dp_prepaid{0, 0, 0};  // added to j's exchange
  Vec3 acc{0, 0, 0};                      // subtracted from j's acc_hydro (active j)
  double dE = 0, dE_prepaid = 0;          // subtracted from j's exchange
  double dthermal = 0, vsig = 0;          // active j: its rate of u and signal speed
  bool active = false;
};

// Everything paid to one query particle by the pairs found on one rank.
struct FluxResult {
  Vec3 dp{0, 0, 0}, dp_prepaid{0, 0, 0}, dp_dt{0, 0, 0};
  double dE = 0, dE_prepaid = 0, dE_dt = 0, vsig = 0;
  long long pairs = 0;
  int failed = 0;
  void add(const FluxResult& o) {
    for (int d = 0; d < 3; ++d) {
      dp[d] += o.dp[d];
      dp_prepaid[d] += o.dp_prepaid[d];
      dp_dt[d] += o.dp_dt[d];
    }
    dE += o.dE;
    dE_prepaid += o.dE_prepaid;
    dE_dt += o.dE_dt;
    vsig = std::max(vsig, o.vsig);
    pairs += o.pairs;
    failed += o.failed;
  }
};

// The net exchange of one particle at this sync point (applied after the loop).
struct Exchange {
  Vec3 dp{0, 0, 0}, dp_prepaid{0, 0, 0};
  double dE = 0, dE_prepaid = 0;
};

// A pair whose Riemann problem failed at every fall-back (numerics.md 4.9.5 step 4).
struct FailedPair {
  ParticleId id_i, id_j;
  Vec3 pos_i;
  double rho_i, P_i, rho_j, P_j;
};

// Thermal plus peculiar kinetic energy of the local gas (comoving: v = w / a).
double energy_of_gas(const particles::ParticleStore& p, double inv_a2) {
  double e = 0;
  for (std::size_t i = 0; i < p.n_gas(); ++i) {
    const Vec3& v = p.vel[i];
    e += p.mass[i] * (p.thermal[i] + 0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) * inv_a2);
  }
  return e;
}

// The counters the flux loop fills, in the order they are reduced over ranks.
std::array<std::uint64_t*, 20> flux_counter_fields(MfmCounters& c) {
  auto& ch = c.pair.chain;
  return {&c.pair.pairs,
          &c.pair.sph_faces,
          &c.pair.first_order_faces,
          &c.pair.adiabatic_faces,
          &c.pair.primary_fallbacks,
          &c.pair.zero_faces,
          &c.dual_energy,
          &c.u_floor,
          &c.energy_returned,
          &c.energy_unreturned,
          &ch.calls,
          &ch.vacuum_precheck,
          &ch.hllc_simple_bad,
          &ch.hllc_einfeldt_bad,
          &ch.pvrs_bad,
          &ch.exact_bad,
          &ch.pressure_floor,
          &ch.first_order_retry,
          &ch.zero_velocity_retry,
          &ch.failures};
}

// A particle whose dual-energy switch or u floor changed the total energy by `amount`, and the
// neighbours' weight sum / largest kernel shape (first pass) or its share factor (second).
struct ReturnQuery {
  Vec3 pos;
  double radius;
  ParticleId id;
  double factor;  // second pass: amount / weight sum (capped)
};
struct ReturnResult {
  double weight = 0;  // sum_j m_j u_j w(r_kj / H_k)
  double w_max = 0;   // largest w(r_kj / H_k)
};

// Give back the energy that the safeguards of this sync point created (or take back what they
// destroyed) from the neighbours within H_k of each such particle k, in proportion to their
// thermal energy times the kernel shape: m_j du_j = -amount_k m_j u_j w_kj / sum_l m_l u_l w_kl.
// The total energy of the exchange is then conserved to round-off (numerics.md 8.2) while each
// safeguard keeps its particle's u positive; a neighbour never gives more than half of its u
// (else the rest stays unreturned and is counted).
void return_safeguard_energy(const mpi::Communicator& comm, const mpi::DomainExtents& extents,
                             const Box& box, tree::Octree<D>& tree, bool tree_built,
                             particles::ParticleStore& p, const std::vector<double>& created,
                             MfmCounters& counters) {
  const std::size_t n_gas = p.n_gas();
  std::vector<std::size_t> sources;
  for (std::size_t k = 0; k < n_gas; ++k)
    if (created[k] != 0) sources.push_back(k);
  if (!comm.any(!sources.empty())) return;
  if (!tree_built) tree.build(p.pos.data(), n_gas, box);
  const std::vector<double> u0(p.thermal.begin(), p.thermal.begin() + n_gas);
  std::vector<ReturnResult> sum(n_gas);
  auto query = [&](std::size_t k, double factor) {
    return ReturnQuery{p.pos[k], p.hsml[k], p.id[k], factor};
  };
  auto shape = [](double r2, double H) {
    double w, dw;
    Kernel::eval(std::sqrt(r2) / H, w, dw);
    return w;
  };
  mpi::import_export<ReturnQuery, ReturnResult>(
      comm, extents, box, sources, [&](std::size_t k) { return query(k, 0.0); },
      [&](const ReturnQuery& q) {
        ReturnResult res;
        tree.for_each_gather(q.pos, q.radius, [&](std::size_t j, const Vec3&, double r2) {
          if (p.id[j] == q.id) return;
          const double w = shape(r2, q.radius);
          res.weight += p.mass[j] * u0[j] * w;
          res.w_max = std::max(res.w_max, w);
        });
        return res;
      },
      [&](std::size_t k, const ReturnResult& r) {
        sum[k].weight += r.weight;
        sum[k].w_max = std::max(sum[k].w_max, r.w_max);
      },
      /*symmetric=*/false);
  std::vector<double> du(n_gas, 0.0);
  mpi::import_export<ReturnQuery, ReturnResult>(
      comm, extents, box, sources,
      [&](std::size_t k) {
        const ReturnResult& s = sum[k];
        double factor = s.weight > 0 ? created[k] / s.weight : 0.0;
        // A neighbour's relative loss is factor * w <= factor * w_max: at most one half.
        const bool capped = s.weight > 0 && factor * s.w_max > 0.5;
        if (capped) factor = 0.5 / s.w_max;
        if (capped || !(s.weight > 0)) ++counters.energy_unreturned;
        ++counters.energy_returned;
        return query(k, factor);
      },
      [&](const ReturnQuery& q) {
        tree.for_each_gather(q.pos, q.radius, [&](std::size_t j, const Vec3&, double r2) {
          if (p.id[j] != q.id) du[j] -= q.factor * u0[j] * shape(r2, q.radius);
        });
        return ReturnResult{};
      },
      [](std::size_t, const ReturnResult&) {}, /*symmetric=*/false);
  for (std::size_t j = 0; j < n_gas; ++j) {
    if (du[j] == 0) continue;
    if (u0[j] + du[j] < 0.5 * u0[j]) {  // several sources at once: the floor holds
      ++counters.energy_unreturned;
      du[j] = -0.5 * u0[j];
    }
    p.thermal[j] += du[j];
  }
}

}  // namespace

void MfmCounters::merge(const MfmCounters& o) {
  pair.merge(o.pair);
  regularised += o.regularised;
  singular += o.singular;
  dual_energy += o.dual_energy;
  u_floor += o.u_floor;
  energy_returned += o.energy_returned;
  energy_unreturned += o.energy_unreturned;
}

double apply_exchange(Vec3& w, double& u, double m, const Vec3& dp, double dE, double eta,
                      MfmCounters& counters, double* created, double a) {
  // dp and dE are physical (peculiar momentum, energy); w = a v changes by a dp / m.
  const double ia = 1 / a;
  double dke = 0, vdp = 0, v2 = 0;
  for (int d = 0; d < 3; ++d) {
    const double dv = dp[d] / m;
    const double v = w[d] * ia;
    dke += (v + 0.5 * dv) * dp[d];
    vdp += v * dp[d];
    w[d] += dv * a;
    v2 += (v + dv) * (v + dv);
  }
  const double du_conserved = (dE - dke) / m;  // m u + m v^2 / 2 changes by exactly dE
  double du = du_conserved;
  if (eta > 0 && u + du < eta * (u + du + 0.5 * v2)) {
    // Kinetic-dominated: u from the difference of two large energies is unreliable; use the
    // separately evolved (primitive-rate) change (Bryan et al. 1995; numerics.md 4.11).
    const double du_prim = (dE - vdp) / m;
    if (du_prim != du) {
      ++counters.dual_energy;
      du = du_prim;
    }
  }
  if (u + du < 0.5 * u) {  // GIZMO: never lose more than half of u in one update
    ++counters.u_floor;
    du = -0.5 * u;
  }
  u += du;
  if (created) *created = du == du_conserved ? 0.0 : m * (du - du_conserved);
  return du;
}

MfmSettings read_mfm_settings(const params::ParameterSet& p) {
  MfmSettings s;
  s.pair.gamma = p.get_double("GammaAdiabatic");
  s.pair.entropic_switch = static_cast<int>(p.get_int("MfmEntropicSwitch"));
  s.dual_energy_eta = p.get_double("MfmDualEnergyEta");
  s.neighbour_control = p.get_int("MfmNeighbourControl") != 0;
  if (p.get_int("SelfGravityOn") != 0) {
    // GIZMO's face-switch thresholds with self-gravity (numerics.md 4.11).
    s.pair.eps_big = 0.6;
    s.pair.eps_small = 1e-2;
  }
  s.wake.wake_factor = p.get_double("WakeUpFactor");
  s.wake.max_bin_delta = static_cast<int>(p.get_int("TimeBinNeighbourMaxDelta"));
  // numerics.md 4.6.1 and 0.1: d_i = max(H_i, r_max), no overshoot by default. GIZMO's
  // pure-hydro form (d = H, s = 0.1) measured worse here (Sod 3D 147k L1(rho) 0.0135 vs 0.0133,
  // Toro 123 L1(P) +40 %, Sedov 3D shock scatter x3), so it is an option, not the default.
  s.limiter_d_uses_rmax = true;
  s.limiter_overshoot = 0.0;
  s.limiter_alpha_scale = 1.0;
  switch (p.get_int("MfmSlopeLimiterTolerance")) {
    case 0:  // conservative
      s.limiter_alpha_scale = 2.0;
      break;
    case 2:  // aggressive
      s.limiter_alpha_scale = 0.5;
      s.limiter_overshoot = 0.125;
      s.limiter_d_uses_rmax = false;
      break;
    case 3:  // GIZMO's pure-hydro form
      s.limiter_overshoot = 0.1;
      s.limiter_d_uses_rmax = false;
      break;
    default:
      break;
  }
  return s;
}

MfmStats compute_fluxes(const mpi::Communicator& comm, const Box& box, particles::ParticleStore& p,
                        const std::vector<std::size_t>& active, const MfmSettings& s,
                        const SyncPoint& sp, MfmCounters& counters, const NeighbourLists& lists) {
  MfmStats stats;
  const IntTime now = sp.now;
  const std::size_t n_gas = p.n_gas();
  // With valid lists, local queries replay them; the tree serves imported queries only (and
  // every query when the lists are stale).
  const bool have_lists = lists.valid_for(now, n_gas, active);
  std::vector<std::uint32_t> slot_of;  // particle -> position in `active` (lists)
  if (have_lists) {
    slot_of.assign(n_gas, 0);
    for (std::size_t k = 0; k < active.size(); ++k) slot_of[active[k]] = std::uint32_t(k);
  }
  GasTree gas = GasTree::make(comm, box, p, !have_lists || comm.size() > 1);
  const int me = comm.rank();
  const tree::PeriodicWrap wrap(box);
  const auto t1 = std::chrono::steady_clock::now();
  stats.tree_seconds = gas.seconds;
  // Comoving (numerics.md 7.4): physical sides, the area a^2 A_c, dw = a dp / m.
  const Expansion& ex = sp.cosmo;
  const double sf = ex.a, a2 = sf * sf, ia = ex.inv_a();
  PairSettings pair_settings = s.pair;
  pair_settings.hubble_flow = ex.hubble_a();
  const double e_before = comm.ordered_sum(energy_of_gas(p, ia * ia));

  const std::size_t n_active = active.size();
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n_active; ++a) {
    const std::size_t i = active[a];
    p.acc_hydro[i] = {0, 0, 0};
    p.dthermal_dt[i] = 0;
    p.prepaid_thermal[i] = 0;
  }
  const double half_tick = 0.5 * sp.tick;
  std::vector<Exchange> exchange(n_gas);  // net (dp, dE) of each local particle
  MfmCounters local;
  // Per thread (pair() runs on threads): the pair counters, summed after the loop, and the
  // failed pairs, sorted after it by their IDs (the same list for any number of threads).
  std::vector<threads::Padded<PairCounters>> thread_counters(
      static_cast<std::size_t>(threads::count()));
  std::vector<threads::Padded<std::vector<FailedPair>>> thread_failures(thread_counters.size());
  const double eta = s.dual_energy_eta;

  for_each_active_pair<MfmSide, FluxResult, PartnerShare>(
      comm, gas, box, p, active, sp, s.wake,
      [&](std::size_t i) {
        MfmSide side = side_of(p, i, ex);
        side.rank = me;
        side.slot = have_lists ? slot_of[i] : 0;
        return side;
      },
      [&](const MfmSide& a, auto&& search, auto&& f) {
        if (have_lists && a.rank == me)
          replay_list(wrap, lists, a.slot, p.pos.data(), a.pos, f);
        else
          search(f);
      },
      [&](const MfmSide& a, std::size_t j, bool j_active, const Vec3& dx, double r2,
          FluxResult& res, PartnerShare& share, int thread) {
        const MfmSide b = side_of(p, j, ex);  // gathered from the columns, no per-step table
        const double r = std::sqrt(r2);
        PairFlux f = pair_flux<D, Kernel, BuildSolver, BuildFaceLimiter>(
            a, b, dx, r, pair_settings, thread_counters[std::size_t(thread)].value);
        ++res.pairs;
        res.vsig = std::max(res.vsig, f.vsig);
        if (f.failed) {
          ++res.failed;
          thread_failures[std::size_t(thread)].value.push_back(
              {a.id, p.id[j], a.pos, a.rho, a.P, b.rho, b.P});
          return -1.0;  // no exchange, no wake-up test
        }
        for (int d = 0; d < 3; ++d) f.dp_dt[d] *= a2;  // physical rates through a^2 A_c
        f.dE_dt *= a2;
        const time::PairWeight w = time::pair_weight(a.sched, b.sched, now);
        const double wt = w.weight2 * half_tick, wp = w.prepaid2 * half_tick;
        for (int d = 0; d < 3; ++d) {
          res.dp[d] += f.dp_dt[d] * wt;
          res.dp_prepaid[d] += f.dp_dt[d] * wp;
          res.dp_dt[d] += f.dp_dt[d];
          share.dp[d] = -f.dp_dt[d] * wt;
          share.dp_prepaid[d] = -f.dp_dt[d] * wp;
        }
        res.dE += f.dE_dt * wt;
        res.dE_prepaid += f.dE_dt * wp;
        res.dE_dt += f.dE_dt;
        // The partner (local here, whatever rank the query came from) gets the opposite, in its
        // exchange, applied once after the loop (the dual-energy switch and the u floor then see
        // the net exchange of the sync point).
        share.dE = f.dE_dt * wt;
        share.dE_prepaid = f.dE_dt * wp;
        share.active = j_active;
        if (j_active) {  // rates for the prediction are kept for active particles only
          const double mj = p.mass[j];
          double vdp = 0;
          for (int d = 0; d < 3; ++d) {
            share.acc[d] = f.dp_dt[d] / mj * sf;
            vdp -= b.vel[d] * f.dp_dt[d];
          }
          share.dthermal = (-f.dE_dt - vdp) / mj;
          share.vsig = f.vsig;
        }
        return f.vsig;
      },
      [&](std::size_t j, const PartnerShare& share) {
        Exchange& e = exchange[j];
        for (int d = 0; d < 3; ++d) {
          e.dp[d] += share.dp[d];
          e.dp_prepaid[d] += share.dp_prepaid[d];
        }
        e.dE -= share.dE;
        e.dE_prepaid -= share.dE_prepaid;
        if (share.active) {
          for (int d = 0; d < 3; ++d) p.acc_hydro[j][d] -= share.acc[d];
          p.dthermal_dt[j] += share.dthermal;
          p.vsig_max[j] = std::max(p.vsig_max[j], share.vsig);
        }
      },
      [&](std::size_t i, const FluxResult& r) {
        const double m = p.mass[i];
        Exchange& e = exchange[i];
        double vdp = 0;
        for (int d = 0; d < 3; ++d) {
          e.dp[d] += r.dp[d];
          e.dp_prepaid[d] += r.dp_prepaid[d];
          p.acc_hydro[i][d] += r.dp_dt[d] / m * sf;
          vdp += p.vel_pred[i][d] * ia * r.dp_dt[d];
        }
        e.dE += r.dE;
        e.dE_prepaid += r.dE_prepaid;
        p.dthermal_dt[i] += (r.dE_dt - vdp) / m;
        p.vsig_max[i] = std::max(p.vsig_max[i], r.vsig);
        stats.pairs += r.pairs;
      });
  for (const auto& c : thread_counters) local.pair.merge(c.value);
  std::vector<FailedPair> failures;
  for (const auto& list : thread_failures)
    failures.insert(failures.end(), list.value.begin(), list.value.end());
  std::sort(failures.begin(), failures.end(), [](const FailedPair& x, const FailedPair& y) {
    return x.id_i < y.id_i || (x.id_i == y.id_i && x.id_j < y.id_j);
  });

  double hubble_energy = 0;  // what the Hubble cooling takes (not an error of the exchange)
  if (ex.hubble != 0) {
    // Hubble cooling of u (numerics.md 7.4): the fluxes of peculiar velocities miss the 3 H of
    // the physical divergence, du/dt = -3 (gamma - 1) H u, paid like a pair of the particle
    // with itself over its own interval (mode C, as its gravity kick). Not in dthermal_dt: the
    // prediction cools u by the exact factor (a_old / a_new)^(3 (gamma - 1)) (drift_to), since
    // a rate per unit physical time would miss that H changes over the drift (a first-order
    // error of the predicted u that the midpoint rule then feeds back: 5e-3 in u by a = 1).
    const double c = -3 * (s.pair.gamma - 1) * ex.hubble;
    for (std::size_t i : active) {
      const double rate = c * p.mass[i] * p.thermal_pred[i];
      const time::StepSchedule sched = time::schedule_of(p, i);
      const time::PairWeight w = time::pair_weight(sched, sched, now);
      exchange[i].dE += rate * w.weight2 * half_tick;
      hubble_energy += rate * w.weight2 * half_tick;
      exchange[i].dE_prepaid += rate * w.prepaid2 * half_tick;
    }
  }
  std::vector<double> created(n_gas, 0.0);  // energy a safeguard added at each particle
  // Apply the net exchange of this sync point to every particle that took part. The prepaid
  // part is booked as momentum and total specific energy, so that the synchronised state
  // (finish_step) holds exactly the energy paid up to now.
  // On threads, each particle on its own; the safeguards' counters per thread (integer sums).
  std::vector<threads::Padded<MfmCounters>> apply_counters(thread_counters.size());
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < n_gas; ++k) {
    const Exchange& e = exchange[k];
    if (e.dE == 0 && e.dp[0] == 0 && e.dp[1] == 0 && e.dp[2] == 0 && e.dE_prepaid == 0) continue;
    const double m = p.mass[k];
    MfmCounters& count = apply_counters[std::size_t(threads::id())].value;
    apply_exchange(p.vel[k], p.thermal[k], m, e.dp, e.dE, eta, count, &created[k], sf);
    for (int d = 0; d < 3; ++d) p.prepaid_vel[k][d] += e.dp_prepaid[d] / m * sf;
    p.prepaid_thermal[k] += e.dE_prepaid / m;
  }
  for (const auto& c : apply_counters) local.merge(c.value);

  return_safeguard_energy(comm, gas.extents, box, gas.tree, gas.built, p, created, local);

  // Every rank learns about failed pairs and stops with the same dump (numerics.md 4.9.5).
  const std::vector<FailedPair> all = comm.allgatherv(failures);
  if (!all.empty()) {
    std::string msg = "MFM flux loop: the Riemann problem of " + std::to_string(all.size()) +
                      " pair(s) failed at every fall-back (HLLC, Einfeldt, PVRS, exact, first "
                      "order, zero velocity):";
    for (std::size_t k = 0; k < all.size() && k < 10; ++k) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "\n  IDs %llu-%llu at (%.6g, %.6g, %.6g): rho %.6g | %.6g, P %.6g | %.6g",
                    static_cast<unsigned long long>(all[k].id_i),
                    static_cast<unsigned long long>(all[k].id_j), all[k].pos_i[0], all[k].pos_i[1],
                    all[k].pos_i[2], all[k].rho_i, all[k].rho_j, all[k].P_i, all[k].P_j);
      msg += buf;
    }
    throw RunError(msg);
  }
  // Global counters (sums over ranks, in the fixed order of flux_counter_fields).
  const auto src = flux_counter_fields(local);
  constexpr int kN = static_cast<int>(src.size());
  long long g[kN];
  for (int k = 0; k < kN; ++k) g[k] = static_cast<long long>(*src[k]);
  comm.allreduce(g, kN, mpi::Op::Sum);
  MfmCounters tot;
  const auto dst = flux_counter_fields(tot);
  for (int k = 0; k < kN; ++k) *dst[k] = static_cast<std::uint64_t>(g[k]);
  counters.merge(tot);

  const double e_after = comm.ordered_sum(energy_of_gas(p, ia * ia)) -
                         (ex.hubble != 0 ? comm.ordered_sum(hubble_energy) : 0.0);
  stats.exchange_energy_error =
      e_before != 0 ? std::abs(e_after - e_before) / std::abs(e_before) : 0.0;
  stats.pairs = comm.sum(stats.pairs);
  stats.loop_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  return stats;
}

}  // namespace gadfly::hydro::mfm
