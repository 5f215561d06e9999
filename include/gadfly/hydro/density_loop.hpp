/// @file density_loop.hpp  The density loop as a template over dimension and kernel, so the pair
/// function inlines; density.cpp instantiates it for the build's configuration and the unit
/// tests for every dimension and kernel.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "gadfly/base/error.hpp"
#include "gadfly/hydro/density.hpp"
#include "gadfly/hydro/h_solver.hpp"
#include "gadfly/hydro/mfm/gradient_matrix.hpp"
#include "gadfly/kernels/kernels.hpp"
#include "gadfly/mpi/import_export.hpp"
#include "gadfly/tree/grouped_search.hpp"
#include "gadfly/tree/octree.hpp"

namespace gadfly::hydro {
namespace detail {

/// What a neighbour loop needs to know about the particle it serves.
struct DensityQuery {
  Vec3 pos;
  Vec3 vel;            // velocity at the current time (predicted for inactive particles)
  double radius;       // the trial H_i
  double sound_speed;  // c_i, for the signal speed (numerics.md 5.1)
};

/// Kernel sums of numerics.md 2.1 and 2.5 over the neighbours found on one rank.
struct DensitySums {
  double omega = 0;      // sum_j W_ij(H_i)
  double domega_dh = 0;  // d omega / d H_i
  double rho = 0;        // sum_j m_j W_ij(H_i)
  double div = 0;        // sum_j dW/dr (x_ij . v_ij) / r_ij
  Vec3 curl{0, 0, 0};    // sum_j dW/dr (v_ij x x_ij) / r_ij
  double drho_dh = 0;    // d rho / d H_i (numerics.md 2.4)
  double shock_r = 0;    // sum_j sign(div v_j) m_j W_ij (Cullen & Dehnen 2010 limiter)
  double vsig = 0;       // max_j c_i + c_j - 3 min(0, v_ij . x_ij / r_ij) (numerics.md 5.1)
  double min_bin = 127;  // smallest time bin among the neighbours
  double count = 0;      // neighbours inside H_i

  void add(const DensitySums& o) {
    drho_dh += o.drho_dh;
    shock_r += o.shock_r;
    vsig = std::max(vsig, o.vsig);
    min_bin = std::min(min_bin, o.min_bin);
    omega += o.omega;
    domega_dh += o.domega_dh;
    rho += o.rho;
    div += o.div;
    for (int d = 0; d < 3; ++d) curl[d] += o.curl[d];
    count += o.count;
  }
};

/// The sums with (kVelocityGradient) or without the moments of the least-squares velocity
/// gradient (SPH ViscosityReconstruction): G = sum_j W_ij v_ij x_ij^T, E = sum_j W_ij x_ij
/// x_ij^T, grad v = G E^-1, exact for linear fields (as MFM's, H15 eq. 12). A loop without
/// them carries (and sends to other ranks) only DensitySums.
template <bool kVelocityGradient>
struct SumsOf : DensitySums {};
template <>
struct SumsOf<true> : DensitySums {
  Mat3 vel_moment{};
  Sym3 pos_moment{};
  void add(const SumsOf& o) {
    DensitySums::add(o);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) vel_moment[a][b] += o.vel_moment[a][b];
    for (int k = 0; k < 6; ++k) pos_moment[k] += o.pos_moment[k];
  }
};

/// Evaluate a query against the local tree (numerics.md 2.1, 2.5). kSphSums false skips the
/// sums only SPH reads (mass density, d rho / dH, the Cullen-Dehnen R_i and the SPH signal
/// speed): MFM takes rho = m omega and its signal speed from the gradient loop. kVelocityGradient
/// adds the moments of the least-squares velocity gradient.
/// search(f) calls f(j, dx, r2) for the particles within q.radius (the tree's gather search).
template <int Dim, class Kernel, bool kSphSums = true, bool kVelocityGradient = false, class Search>
SumsOf<kVelocityGradient> density_sums(Search&& search, const particles::ParticleStore& p,
                                       const DensityQuery& q) {
  SumsOf<kVelocityGradient> s;
  const double H = q.radius;
  const double inv_h = 1.0 / H;
  const double norm = Kernel::kNorm * kernels::detail::ipow<Dim>(inv_h);  // C_D / H^D
  const double norm_d = norm * inv_h;                                     // C_D / H^(D+1)
  search([&](std::size_t j, const Vec3& dx, double r2) {
    const double r = std::sqrt(r2);
    const double u = r * inv_h;
    double w, dw;
    Kernel::eval(u, w, dw);
    const double W = norm * w;
    // dW/dH = -C_D/H^(D+1) [D w + q w'] (numerics.md 1.1)
    const double dWdH = -norm_d * (Dim * w + u * dw);
    s.omega += W;
    s.domega_dh += dWdH;
    if constexpr (kSphSums) {
      s.rho += p.mass[j] * W;
      s.drho_dh += p.mass[j] * dWdH;
      s.shock_r += (p.div_v[j] < 0 ? -1.0 : 1.0) * p.mass[j] * W;
    }
    s.count += 1;
    s.min_bin = std::min<double>(s.min_bin, p.time_bin[j]);
    if (r > 0) {
      const double dWdr_over_r = norm_d * dw / r;
      const Vec3& vj = p.vel_pred[j];
      const Vec3 vij{q.vel[0] - vj[0], q.vel[1] - vj[1], q.vel[2] - vj[2]};
      const double xv = dx[0] * vij[0] + dx[1] * vij[1] + dx[2] * vij[2];
      if constexpr (kSphSums)
        s.vsig = std::max(s.vsig, q.sound_speed + p.sound_speed[j] - 3 * std::min(0.0, xv / r));
      s.div += dWdr_over_r * xv;
      s.curl[0] += dWdr_over_r * (vij[1] * dx[2] - vij[2] * dx[1]);
      s.curl[1] += dWdr_over_r * (vij[2] * dx[0] - vij[0] * dx[2]);
      s.curl[2] += dWdr_over_r * (vij[0] * dx[1] - vij[1] * dx[0]);
      if constexpr (kVelocityGradient) {
        for (int a = 0; a < Dim; ++a)
          for (int b = 0; b < Dim; ++b) s.vel_moment[a][b] += W * vij[a] * dx[b];
        mfm::add_outer<Dim>(s.pos_moment, dx, W);
      }
    }
  });
  return s;
}

/// MFM neighbour-number factor f_N (numerics.md 2.3, GIZMO) from the condition number and the
/// face-closure error of the particle's last gradient loop: more neighbours where the
/// least-squares matrix is poorly conditioned or the faces do not close. At most 2.
inline double mfm_neighbour_factor(double n_cond, double fce) {
  constexpr double kDanger = 1e3;        // N_cond^danger (numerics.md 4.3 item 3)
  constexpr double kC0 = 0.1 * kDanger;  // c_0
  double f = 1.0;
  if (n_cond > kC0) f = std::min(2.0, std::sqrt(1.0 + (n_cond - kC0) / kDanger));
  if (fce > 0.35) f = std::max(f, std::min(fce / 0.35, 2.0));
  return f;
}

/// Initial H from a coarse global grid of counts: rank-independent, so the iteration takes the
/// same path on any number of ranks (numerics.md 2.2 item 1: any positive guess works).
template <int Dim>
void guess_smoothing_lengths(const mpi::Communicator& comm, particles::ParticleStore& p,
                             const std::vector<std::size_t>& active, double n_target) {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < p.n_gas(); ++i)
    for (int d = 0; d < Dim; ++d) {
      lo[d] = std::min(lo[d], p.pos[i][d]);
      hi[d] = std::max(hi[d], p.pos[i][d]);
    }
  for (int d = 0; d < Dim; ++d) {
    lo[d] = comm.min(lo[d]);
    hi[d] = comm.max(hi[d]);
  }
  const long long n_total = comm.sum(static_cast<long long>(p.n_gas()));
  // About n_target particles per cell on average, at most 32 cells per axis.
  const double cells_wanted = std::max(1.0, static_cast<double>(n_total) / std::max(n_target, 1.0));
  const int per_axis = std::clamp(static_cast<int>(std::pow(cells_wanted, 1.0 / Dim)), 1, 32);
  std::size_t n_cells = 1;
  for (int d = 0; d < Dim; ++d) n_cells *= per_axis;
  Vec3 width{1, 1, 1};
  double cell_volume = 1;
  for (int d = 0; d < Dim; ++d) {
    width[d] = std::max(hi[d] - lo[d], 1e-300) / per_axis;
    cell_volume *= width[d];
  }
  auto cell_of = [&](const Vec3& x) {
    std::size_t c = 0;
    for (int d = Dim - 1; d >= 0; --d) {
      int k = static_cast<int>((x[d] - lo[d]) / width[d]);
      c = c * per_axis + static_cast<std::size_t>(std::clamp(k, 0, per_axis - 1));
    }
    return c;
  };
  std::vector<long long> counts(n_cells, 0);
  for (std::size_t i = 0; i < p.n_gas(); ++i) ++counts[cell_of(p.pos[i])];
  comm.allreduce(counts.data(), static_cast<int>(n_cells), mpi::Op::Sum);
  const double vd = kernels::kUnitBallVolume<Dim>;
  for (std::size_t i : active) {
    const double n_local = std::max<double>(counts[cell_of(p.pos[i])], 1.0) / cell_volume;
    p.hsml[i] = std::pow(n_target / (vd * n_local), 1.0 / Dim);
  }
}

/// The density loop; compute_density_impl below chooses kVelocityGradient.
template <int Dim, class Kernel, bool kSphSums, bool kVelocityGradient>
DensityStats density_loop(const mpi::Communicator& comm, const Box& box,
                          particles::ParticleStore& p, const std::vector<std::size_t>& active,
                          const DensityOptions& opts) {
  using DensitySums = SumsOf<kVelocityGradient>;
  DensityStats stats;
  if (!kSphSums && !opts.own_mass_density)
    GADFLY_FATAL("density loop: the MFM sums need own_mass_density (rho = m omega)");
  stats.particles = comm.sum(static_cast<long long>(active.size()));
  if (stats.particles == 0) return stats;

  const std::size_t n_gas = p.n_gas();
  const auto clock_start = std::chrono::steady_clock::now();
  tree::Octree<Dim> tree(p.pos.data(), n_gas, box);
  const auto clock_tree = std::chrono::steady_clock::now();
  stats.tree_seconds = std::chrono::duration<double>(clock_tree - clock_start).count();
  const auto extents = mpi::DomainExtents::gather(
      comm, std::vector<Vec3>(p.pos.begin(), p.pos.begin() + n_gas), nullptr, box);

  if (opts.guess_hsml) guess_smoothing_lengths<Dim>(comm, p, active, opts.des_num_ngb);

  HSolverSettings hs;
  hs.dim = Dim;
  hs.target = opts.des_num_ngb;
  hs.tolerance = opts.max_num_ngb_deviation;
  hs.h_min = opts.min_hsml;
  // The nearest-image search is complete up to half the shortest periodic side.
  hs.h_max = tree.max_search_radius();
  if (opts.max_hsml > 0 && (hs.h_max <= 0 || opts.max_hsml < hs.h_max)) hs.h_max = opts.max_hsml;
  if (!std::isfinite(hs.h_max)) hs.h_max = 0;
  hs.max_iterations = opts.max_iterations;

  // Per-particle target factor (MFM, numerics.md 2.3): from the stored N_cond and FCE of the
  // last gradient loop, fixed during this loop (they are re-measured only after it, so GIZMO's
  // hysteresis against a condition number that jumps within the iteration is not needed).
  std::vector<double> f_n(active.size(), 1.0);
  if (opts.mfm_neighbour_control && p.n_cond.size() >= n_gas && p.fce.size() >= n_gas) {
    for (std::size_t k = 0; k < active.size(); ++k) {
      f_n[k] = mfm_neighbour_factor(p.n_cond[active[k]], p.fce[active[k]]);
      if (f_n[k] > 1.0) ++stats.raised;
    }
  }
  std::vector<HIterState> state(active.size());
  std::vector<DensitySums> sums(active.size());
  std::vector<std::size_t> todo(active.size());  // positions in `active` still iterating
  for (std::size_t k = 0; k < active.size(); ++k) {
    todo[k] = k;
    if (hs.h_max > 0) p.hsml[active[k]] = std::min(p.hsml[active[k]], hs.h_max);
    if (!(p.hsml[active[k]] > 0)) p.hsml[active[k]] = hs.h_max > 0 ? 0.5 * hs.h_max : 1.0;
  }
  std::vector<std::size_t> slot(n_gas, 0);  // particle index -> position in `active`
  for (std::size_t k = 0; k < active.size(); ++k) slot[active[k]] = k;
  std::vector<std::size_t> failed;
  const double vd = kernels::kUnitBallVolume<Dim>;

  while (comm.any(!todo.empty())) {
    ++stats.iterations;
    stats.evaluations += static_cast<long long>(todo.size());
    std::vector<std::size_t> targets(todo.size());
    const std::size_t n_targets = todo.size();
#pragma omp parallel for schedule(static)
    for (std::size_t t = 0; t < n_targets; ++t) {
      targets[t] = active[todo[t]];
      sums[todo[t]] = DensitySums{};
    }
    mpi::import_export<DensityQuery, DensitySums>(
        comm, extents, box, targets,
        [&](std::size_t i) {
          return DensityQuery{p.pos[i], p.vel_pred[i], p.hsml[i], p.sound_speed[i]};
        },
        [&](const DensityQuery* q, std::size_t n, DensitySums* out) {  // on threads: pure
          tree::for_each_grouped_parallel<false>(
              tree, q, n, [&](std::size_t t, auto&& search, int) {
                out[t] = density_sums<Dim, Kernel, kSphSums, kVelocityGradient>(search, p, q[t]);
              });
        },
        [&](std::size_t i, const DensitySums& r) { sums[slot[i]].add(r); },
        /*symmetric=*/false);

    // The h-solver's step for each particle on threads (each writes particle i and state[k]
    // only); then, in order, those that go on and those that failed.
    std::vector<HStatus> status(todo.size());
    const std::size_t n_todo = todo.size();
#pragma omp parallel for schedule(static)
    for (std::size_t t = 0; t < n_todo; ++t) {
      const std::size_t k = todo[t];
      const std::size_t i = active[k];
      const DensitySums& s = sums[k];
      double H = p.hsml[i];
      const double n_eff = vd * std::pow(H, Dim) * s.omega;
      // Grad-h factor of the number-density constraint (numerics.md 2.1); 1 if degenerate.
      const double denom = 1.0 + H * s.domega_dh / (Dim * s.omega);
      const double f_tilde = denom > 0.1 ? 1.0 / denom : 1.0;
      HSolverSettings hsk = hs;
      hsk.target *= f_n[k];
      hsk.tolerance *= f_n[k];
      const HStatus st = h_solver_step(hsk, state[k], H, n_eff, f_tilde);
      status[t] = st;
      if (st == HStatus::Continue) {
        p.hsml[i] = H;
        continue;
      }
      p.num_ngb[i] = n_eff;
      p.omega[i] = f_tilde;
      p.rho[i] = opts.own_mass_density ? p.mass[i] * s.omega : s.rho;
      p.div_v[i] = -f_tilde / s.omega * s.div;  // numerics.md 2.5
      for (int d = 0; d < 3; ++d) p.curl_v[i][d] = f_tilde / s.omega * s.curl[d];
      p.cost[i] = static_cast<float>(s.count);
      p.drho_dh[i] = s.drho_dh;
      p.shock_r[i] = kSphSums ? s.shock_r / s.rho : 0.0;
      // Includes j = i; the symmetric signal speed of the last force loop (pairs inside H_j
      // only) is kept when larger, so the new step also respects neighbours with larger H.
      p.vsig_max[i] = std::max({s.vsig, 2 * p.sound_speed[i], p.vsig_max[i]});
      p.min_ngb_bin[i] = static_cast<std::int8_t>(s.min_bin);
      if constexpr (kVelocityGradient) {
        // grad v = G E^-1 with E's inverse regularised as MFM's (numerics.md 4.3); a singular
        // E gives 0, and the viscosity of that particle's pairs is not reconstructed.
        const mfm::InverseResult inv = mfm::invert_gradient_matrix<Dim>(s.pos_moment, H);
        for (int a = 0; a < 3; ++a) p.grad_vel[i][a] = mfm::sym_mul<Dim>(inv.B, s.vel_moment[a]);
      }
    }
    std::vector<std::size_t> next;
    for (std::size_t t = 0; t < n_todo; ++t) {
      const std::size_t k = todo[t];
      if (status[t] == HStatus::Continue) {
        next.push_back(k);
        continue;
      }
      if (status[t] == HStatus::Failed) failed.push_back(active[k]);
      if (state[k].at_limit) ++stats.at_limit;
    }
    todo.swap(next);
  }
  stats.loop_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_tree).count();
  stats.at_limit = comm.sum(stats.at_limit);
  stats.raised = comm.sum(stats.raised);
  stats.evaluations = comm.sum(stats.evaluations);

  // Non-convergence: every rank learns the list and throws the same error.
  struct Failure {
    ParticleId id;
    Vec3 pos;
    double n_eff, H;
  };
  std::vector<Failure> mine;
  for (std::size_t i : failed) mine.push_back({p.id[i], p.pos[i], p.num_ngb[i], p.hsml[i]});
  const std::vector<Failure> all = comm.allgatherv(mine);
  if (!all.empty()) {
    std::string msg = "density loop: smoothing length of " + std::to_string(all.size()) +
                      " particle(s) did not converge in " + std::to_string(opts.max_iterations) +
                      " iterations (DesNumNgb " + std::to_string(opts.des_num_ngb) + " +- " +
                      std::to_string(opts.max_num_ngb_deviation) + "):";
    for (std::size_t k = 0; k < all.size() && k < 10; ++k) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "\n  ID %llu at (%.6g, %.6g, %.6g): N = %.4g with H = %.6g",
                    static_cast<unsigned long long>(all[k].id), all[k].pos[0], all[k].pos[1],
                    all[k].pos[2], all[k].n_eff, all[k].H);
      msg += buf;
    }
    msg += "\n  check the ICs for overlapping particles, or raise MaxNumNgbDeviation";
    throw RunError(msg);
  }
  return stats;
}

}  // namespace detail

/// The density loop for dimension Dim and kernel Kernel (see density.hpp); kSphSums false
/// (MFM) needs opts.own_mass_density and leaves drho_dh and shock_r at zero.
template <int Dim, class Kernel, bool kSphSums = true>
DensityStats compute_density_impl(const mpi::Communicator& comm, const Box& box,
                                  particles::ParticleStore& p,
                                  const std::vector<std::size_t>& active,
                                  const DensityOptions& opts) {
  return opts.velocity_gradient
             ? detail::density_loop<Dim, Kernel, kSphSums, true>(comm, box, p, active, opts)
             : detail::density_loop<Dim, Kernel, kSphSums, false>(comm, box, p, active, opts);
}

}  // namespace gadfly::hydro
