// MFM gradient loop (numerics.md 4.3, 4.5, 4.6): one pass over the pairs r < max(H_i, H_j) of
// every active particle accumulates the second-moment matrix E_i, the closure vector S_i, the
// unnormalised gradient sums of rho, P and v, the neighbour extrema and the signal speed; the
// matrix is then inverted and regularised and the gradients limited (stage 1).
#include <algorithm>
#include <chrono>
#include <cmath>

#include "gadfly/base/error.hpp"
#include "gadfly/base/threads.hpp"
#include "gadfly/hydro/eos.hpp"
#include "gadfly/hydro/mfm/gradient_matrix.hpp"
#include "gadfly/hydro/mfm/mfm_config.hpp"
#include "gadfly/hydro/mfm/mfm_scheme.hpp"
#include "gadfly/hydro/mfm/neighbour_lists.hpp"
#include "gadfly/hydro/neighbour_batch.hpp"
#include "gadfly/mpi/import_export.hpp"
#include "gadfly/tree/grouped_search.hpp"
#include "gadfly/tree/octree.hpp"

namespace gadfly::hydro::mfm {
namespace {

constexpr int D = kDim;
using Kernel = BuildKernel;
constexpr int kFields = 2 + D;  // rho, P, v_0 .. v_(D-1)

struct GradientQuery {
  Vec3 pos, vel;
  double radius;
  double rho, P, c;
  ParticleId id;
  int rank;            // the query's home rank
  std::uint32_t slot;  // its position in `active` there (neighbour lists)
};

struct GradientSums {
  Sym3 E{0, 0, 0, 0, 0, 0};
  Vec3 S{0, 0, 0};
  Vec3 g[kFields] = {};       // sum_j (phi_j - phi_i)(x_j - x_i) W(r, H_i)
  double dmax[kFields] = {};  // max_j (phi_j - phi_i), from 0
  double dmin[kFields] = {};
  double rmax = 0, vsig = 0;
  double min_bin = 127;
  long long pairs = 0;
  void add(const GradientSums& o) {
    for (int k = 0; k < 6; ++k) E[k] += o.E[k];
    for (int k = 0; k < 3; ++k) S[k] += o.S[k];
    for (int f = 0; f < kFields; ++f) {
      for (int k = 0; k < 3; ++k) g[f][k] += o.g[f][k];
      dmax[f] = std::max(dmax[f], o.dmax[f]);
      dmin[f] = std::min(dmin[f], o.dmin[f]);
    }
    rmax = std::max(rmax, o.rmax);
    vsig = std::max(vsig, o.vsig);
    min_bin = std::min(min_bin, o.min_bin);
    pairs += o.pairs;
  }
};

inline double field(const particles::ParticleStore& p, std::size_t j, int f) {
  return f == 0 ? p.rho[j] : f == 1 ? p.pressure[j] : p.vel_pred[j][f - 2];
}
inline double field(const GradientQuery& q, int f) {
  return f == 0 ? q.rho : f == 1 ? q.P : q.vel[f - 2];
}

// Second pass of the per-neighbour cell limiters (AREPO, TVD): min_j of their factor.
struct LimiterQuery {
  Vec3 pos;
  double radius;
  double phi[kFields];
  Vec3 g[kFields];
  limiters::CellBounds bounds[kFields];
  ParticleId id;
  int rank;
  std::uint32_t slot;
};
struct LimiterResult {
  double alpha[kFields];
  void add(const LimiterResult& o) {
    for (int f = 0; f < kFields; ++f) alpha[f] = std::min(alpha[f], o.alpha[f]);
  }
};

// One query's gradient sums over its batch (the pair terms of compute_gradients), kLanes
// neighbours at a time with one partial sum per lane; the lanes are summed in lane order.
GradientSums batch_gradient_sums(const NeighbourBatch<D>& b, const particles::ParticleStore& p,
                                 const GradientQuery& q) {
  constexpr std::size_t L = kLanes;
  const double H = q.radius, inv_H = 1.0 / H;
  const double norm = Kernel::kNorm / std::pow(H, D);
  double phi_q[kFields];
  for (int f = 0; f < kFields; ++f) phi_q[f] = field(q, f);
  const double* c = p.sound_speed.data();
  const Vec3* vel = p.vel_pred.data();
  alignas(64) double E[6][L] = {}, S[D][L] = {}, g[kFields][D][L] = {};
  alignas(64) double dmax[kFields][L] = {}, dmin[kFields][L] = {}, rmax[L] = {}, vsig[L] = {};
  for (std::size_t v0 = 0; v0 < b.padded_size(); v0 += L) {
#pragma omp simd
    for (std::size_t l = 0; l < L; ++l) {
      const std::size_t v = v0 + l;
      const double m = b.lane_weight(v);  // 0 for the pad entries
      const std::uint32_t j = b.j(v);
      const double r = std::sqrt(b.r2(v));
      double x[D];  // x_j - x_i
      for (int a = 0; a < D; ++a) x[a] = -b.dx(a, v);
      double dphi[kFields];
      for (int f = 0; f < kFields; ++f) {
        dphi[f] = m * (field(p, j, f) - phi_q[f]);
        dmax[f][l] = std::max(dmax[f][l], dphi[f]);
        dmin[f][l] = std::min(dmin[f][l], dphi[f]);
      }
      rmax[l] = std::max(rmax[l], m * r);
      double xv = 0;  // x_ij . v_ij
      for (int a = 0; a < D; ++a) xv -= x[a] * (q.vel[a] - vel[j][a]);
      // MFM pair signal speed c_i + c_j - min(0, v_ij . x_ij / r) (numerics.md 4.10).
      vsig[l] = std::max(vsig[l], m * (q.c + c[j] - std::min(0.0, xv / r)));
      double w, dw;
      Kernel::eval(r * inv_H, w, dw);  // 0 for r >= H: those pairs add to the extrema only
      const double W = m * norm * w;
      // add_outer()'s layout of E: xx, yy, zz, xy, xz, yz
      E[0][l] += W * x[0] * x[0];
      if constexpr (D >= 2) {
        E[1][l] += W * x[1] * x[1];
        E[3][l] += W * x[0] * x[1];
      }
      if constexpr (D >= 3) {
        E[2][l] += W * x[2] * x[2];
        E[4][l] += W * x[0] * x[2];
        E[5][l] += W * x[1] * x[2];
      }
      for (int a = 0; a < D; ++a) S[a][l] -= W * x[a];
      for (int f = 0; f < kFields; ++f)
        for (int a = 0; a < D; ++a) g[f][a][l] += dphi[f] * x[a] * W;
    }
  }
  GradientSums s;
  for (std::size_t l = 0; l < L; ++l) {
    for (int k = 0; k < 6; ++k) s.E[k] += E[k][l];
    for (int a = 0; a < D; ++a) s.S[a] += S[a][l];
    for (int f = 0; f < kFields; ++f) {
      for (int a = 0; a < D; ++a) s.g[f][a] += g[f][a][l];
      s.dmax[f] = std::max(s.dmax[f], dmax[f][l]);
      s.dmin[f] = std::min(s.dmin[f], dmin[f][l]);
    }
    s.rmax = std::max(s.rmax, rmax[l]);
    s.vsig = std::max(s.vsig, vsig[l]);
  }
  s.pairs = static_cast<long long>(b.size());
  return s;
}

}  // namespace

void update_pressure(particles::ParticleStore& p, const std::vector<std::size_t>& gas,
                     double gamma) {
  const IdealGas eos{gamma};
  for (std::size_t i : gas) {
    p.pressure[i] = eos.pressure_from_u(p.rho[i], p.thermal_pred[i]);
    p.sound_speed[i] = eos.sound_speed(p.rho[i], p.pressure[i]);
  }
}

MfmStats compute_gradients(const mpi::Communicator& comm, const Box& box,
                           particles::ParticleStore& p, const std::vector<std::size_t>& active,
                           const MfmSettings& set, IntTime now, MfmCounters& counters,
                           NeighbourLists& lists) {
  MfmStats stats;
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n_gas = p.n_gas();
  tree::Octree<D> tree(p.pos.data(), n_gas, box);
  tree.update_hmax(p.hsml.data());
  std::vector<Vec3> gas_pos(p.pos.begin(), p.pos.begin() + n_gas);
  const auto extents = mpi::DomainExtents::gather(comm, gas_pos, &p.hsml, box);
  const auto t1 = std::chrono::steady_clock::now();
  stats.tree_seconds = std::chrono::duration<double>(t1 - t0).count();

  std::vector<std::size_t> slot(n_gas, 0);  // particle -> position in `active`
  for (std::size_t k = 0; k < active.size(); ++k) slot[active[k]] = k;
  std::vector<GradientSums> sums(active.size());
  if (active.size() >= std::size_t(UINT32_MAX)) GADFLY_FATAL("MFM: too many active particles");
  lists.time = -1;  // valid only once complete
  lists.n_gas = n_gas;
  lists.target = active;
  lists.begin.assign(active.size() + 1, 0);
  lists.index.clear();
  const int me = comm.rank();
  const tree::PeriodicWrap wrap(box);
  std::uint32_t next_slot = 0;  // local queries are evaluated in target order (import_export)
  // One query's sums: search(f) runs its symmetric search (grouped) and fills the thread's
  // batch; a local query's neighbours are appended to *list.
  std::vector<threads::Padded<NeighbourBatch<D>>> batches(
      static_cast<std::size_t>(threads::count()));
  auto gradient_sums = [&](const GradientQuery& q, auto&& search, std::vector<std::uint32_t>* list,
                           NeighbourBatch<D>& batch) {
    batch.clear();
    int min_bin = 127;
    search([&](std::size_t j, const Vec3& dx, double r2) {
      if (p.id[j] == q.id || r2 == 0) return;
      min_bin = std::min<int>(min_bin, p.time_bin[j]);
      batch.push(static_cast<std::uint32_t>(j), dx, r2);
    });
    if (list) list->insert(list->end(), batch.indices(), batch.indices() + batch.size());
    batch.pad(4 * q.radius * q.radius);  // r = 2 H: W = 0
    GradientSums s = batch_gradient_sums(batch, p, q);
    s.min_bin = min_bin;
    return s;
  };
  // Threads: each fills its own list buffer (a contiguous block of queries), and the buffers are
  // joined in thread order, i.e. query order; the lists do not depend on the thread count.
  std::vector<threads::Padded<std::vector<std::uint32_t>>> thread_lists(
      static_cast<std::size_t>(threads::count()));
  std::vector<std::uint32_t> list_length;  // per query of a local batch
  mpi::import_export<GradientQuery, GradientSums>(
      comm, extents, box, active,
      [&](std::size_t i) {
        return GradientQuery{p.pos[i],
                             p.vel_pred[i],
                             p.hsml[i],
                             p.rho[i],
                             p.pressure[i],
                             p.sound_speed[i],
                             p.id[i],
                             me,
                             static_cast<std::uint32_t>(slot[i])};
      },
      [&](const GradientQuery* qs, std::size_t n, GradientSums* out) {
        const bool local = n > 0 && qs[0].rank == me;  // a batch is all local or all imported
        if (local && thread_lists.size() == 1) {       // one thread: straight into the lists
          tree::for_each_grouped_parallel<true>(
              tree, qs, n, [&](std::size_t t, auto&& search, int) {
                if (qs[t].slot != next_slot)
                  GADFLY_FATAL("MFM gradient loop: local queries out of order");
                lists.begin[next_slot++] = static_cast<std::uint32_t>(lists.index.size());
                out[t] = gradient_sums(qs[t], search, &lists.index, batches[0].value);
              });
          return;
        }
        if (local) {
          for (auto& buffer : thread_lists) buffer.value.clear();
          list_length.assign(n, 0);
        }
        tree::for_each_grouped_parallel<true>(
            tree, qs, n, [&](std::size_t t, auto&& search, int thread) {
              std::vector<std::uint32_t>* list = local ? &thread_lists[thread].value : nullptr;
              const std::size_t before = local ? list->size() : 0;
              out[t] = gradient_sums(qs[t], search, list, batches[thread].value);
              if (local) list_length[t] = static_cast<std::uint32_t>(list->size() - before);
            });
        if (!local) return;
        const std::size_t first = lists.index.size();
        for (std::size_t t = 0; t < n; ++t) {
          if (qs[t].slot != next_slot)
            GADFLY_FATAL("MFM gradient loop: local queries out of order");
          lists.begin[next_slot++] = static_cast<std::uint32_t>(lists.index.size());
          lists.index.resize(lists.index.size() + list_length[t]);  // filled just below
        }
        std::size_t at = first;
        for (const auto& buffer : thread_lists) {
          const std::vector<std::uint32_t>& b = buffer.value;
          std::copy(b.begin(), b.end(), lists.index.begin() + std::ptrdiff_t(at));
          at += b.size();
        }
      },
      [&](std::size_t i, const GradientSums& r) { sums[slot[i]].add(r); },
      /*symmetric=*/true);
  if (lists.index.size() >= std::size_t(UINT32_MAX)) GADFLY_FATAL("MFM: neighbour lists overflow");
  lists.begin[active.size()] = static_cast<std::uint32_t>(lists.index.size());
  lists.time = now;

  using Cell = BuildCellLimiter;
  std::vector<LimiterQuery> lq;
  if constexpr (Cell::kNeedsNeighbourPass) lq.resize(active.size());
  long long regularised = 0, singular = 0, pairs = 0;  // integer sums: any order is exact
  const std::size_t n_active = active.size();
#pragma omp parallel for schedule(static) reduction(+ : regularised, singular, pairs)
  for (std::size_t a = 0; a < n_active; ++a) {  // each writes particle i and lq[a] only
    const std::size_t i = active[a];
    const GradientSums& s = sums[slot[i]];
    pairs += s.pairs;
    const double H = p.hsml[i];
    const InverseResult inv = invert_gradient_matrix<D>(s.E, H);
    regularised += inv.regularised;
    singular += inv.singular;
    p.gradmat[i] = inv.B;
    p.n_cond[i] = std::min(inv.n_cond, 1e100);
    const double V = p.mass[i] / p.rho[i];
    p.fce[i] = inv.singular ? 2.0 : face_closure_error<D>(inv.B, s.S, s.E, V);
    p.vsig_max[i] = std::max(s.vsig, p.sound_speed[i]);
    p.min_ngb_bin[i] = static_cast<std::int8_t>(s.min_bin);
    // Stage-1 limiter (numerics.md 4.6.1): alpha_lim rises for badly conditioned matrices.
    limiters::CellLimiterParams cp;
    cp.alpha_lim = set.limiter_alpha_scale * limiters::gizmo_alpha_lim(p.n_cond[i]);
    cp.overshoot = set.limiter_overshoot;
    const double d_lim = set.limiter_d_uses_rmax ? std::max(H, s.rmax) : H;
    Vec3 g[kFields];
    for (int f = 0; f < kFields; ++f) {
      g[f] = sym_mul<D>(inv.B, s.g[f]);
      limiters::CellBounds b{field(p, i, f), s.dmax[f], s.dmin[f], d_lim};
      cp.positive = f < 2;  // rho and P stay positive
      double gd[D];
      for (int k = 0; k < D; ++k) gd[k] = g[f][k];
      const double alpha = Cell::cell_factor(b, limiters::gradient_norm<D>(gd), cp);
      for (int k = 0; k < D; ++k) g[f][k] *= alpha;
      if constexpr (Cell::kNeedsNeighbourPass) {
        lq[slot[i]].bounds[f] = b;
        lq[slot[i]].phi[f] = b.phi;
        lq[slot[i]].g[f] = g[f];
      }
    }
    if constexpr (Cell::kNeedsNeighbourPass) {
      lq[slot[i]].pos = p.pos[i];
      lq[slot[i]].radius = H;
      lq[slot[i]].id = p.id[i];
      lq[slot[i]].rank = me;
      lq[slot[i]].slot = static_cast<std::uint32_t>(slot[i]);
    }
    p.grad_rho[i] = g[0];
    p.grad_p[i] = g[1];
    for (int k = 0; k < 3; ++k) p.grad_vel[i][k] = k < D ? g[2 + k] : Vec3{0, 0, 0};
  }

  if constexpr (Cell::kNeedsNeighbourPass) {
    // AREPO / TVD: the factor is a minimum over the neighbours of the extrapolation to each
    // (midpoint) face, known only once g is (numerics.md 4.6.2-4.6.3).
    std::vector<LimiterResult> alpha(active.size());
    for (auto& a : alpha)
      for (int f = 0; f < kFields; ++f) a.alpha[f] = 1.0;
    mpi::import_export<LimiterQuery, LimiterResult>(
        comm, extents, box, active, [&](std::size_t i) { return lq[slot[i]]; },
        [&](const LimiterQuery& q) {
          LimiterResult res;
          for (int f = 0; f < kFields; ++f) res.alpha[f] = 1.0;
          for_each_listed_or_walk(
              tree, wrap, lists, q.rank == me, q.slot, p.pos.data(), q.pos, q.radius,
              [&](std::size_t j, const Vec3& dx, double r2) {
                if (p.id[j] == q.id || r2 == 0) return;
                for (int f = 0; f < kFields; ++f) {
                  double gx = 0;
                  for (int k = 0; k < D; ++k) gx -= q.g[f][k] * dx[k];  // g . (x_j - x_i)
                  const limiters::NeighbourStep st{0.5 * gx, 0.5 * gx, field(p, j, f) - q.phi[f]};
                  res.alpha[f] = std::min(res.alpha[f], Cell::neighbour_factor(q.bounds[f], st));
                }
              });
          return res;
        },
        [&](std::size_t i, const LimiterResult& r) { alpha[slot[i]].add(r); },
        /*symmetric=*/true);
    for (std::size_t i : active) {
      const double* a = alpha[slot[i]].alpha;
      for (int k = 0; k < D; ++k) {
        p.grad_rho[i][k] *= a[0];
        p.grad_p[i][k] *= a[1];
        for (int c = 0; c < D; ++c) p.grad_vel[i][c][k] *= a[2 + c];
      }
    }
  }
  counters.regularised += static_cast<std::uint64_t>(comm.sum(regularised));
  counters.singular += static_cast<std::uint64_t>(comm.sum(singular));
  stats.pairs = comm.sum(pairs);
  stats.loop_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  return stats;
}

}  // namespace gadfly::hydro::mfm
