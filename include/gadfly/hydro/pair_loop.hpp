/// @file pair_loop.hpp  The interaction engine of the hydro pair loops: the gas tree and the
/// ranks' extents, the local walk or list replay, import/export of queries, the rule that
/// evaluates every pair with an active member exactly once, and the wake-up test of inactive
/// partners (numerics.md 5.4-5.5). The SPH force loop and the MFM flux loop plug their pair
/// physics into for_each_active_pair(); neither repeats this bookkeeping.
///
/// A pair (a, j), a the query (local or imported), j a local gas particle found by the walk,
/// is evaluated here unless j is a itself, coincides with it, or both are active and j has
/// the lower ID (then j's own query evaluates it). An inactive partner is flagged for a
/// wake-up (its step is cut short after the loop) when the pair's signal speed exceeds
/// WakeUpFactor times its own, or its bin is more than TimeBinNeighbourMaxDelta above the
/// query's new bin (Saitoh & Makino 2009; SWIFT's bin rule), unless it already ends by the
/// next sync point.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/base/threads.hpp"
#include "gadfly/base/types.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/mpi/import_export.hpp"
#include "gadfly/particles/particle_store.hpp"
#include "gadfly/time/timeline.hpp"
#include "gadfly/tree/grouped_search.hpp"
#include "gadfly/tree/octree.hpp"

namespace gadfly::hydro {

/// The expansion of space at a sync point (numerics.md 7.1): positions, smoothing lengths,
/// densities and areas are comoving, velocities canonical (w = a^2 dx/dt), u physical, and the
/// store's pressure is P_c = a^3 P (so that P_c / rho_c = P / rho and c is physical). The pair
/// code converts with these factors; a run without comoving integration has a = 1, H = 0, and
/// every conversion multiplies by 1 or adds 0, so its results are bitwise those without them.
struct Expansion {
  double a = 1;       ///< scale factor
  double hubble = 0;  ///< H(a), per unit of physical time
  /// 1 / a: canonical velocity w to peculiar velocity w / a.
  double inv_a() const { return 1 / a; }
  /// a^-3: comoving density (or P_c) to physical.
  double inv_a3() const { return 1 / (a * a * a); }
  /// H a: the Hubble flow's physical velocity per unit of comoving separation.
  double hubble_a() const { return hubble * a; }
};

/// The sync point a pair loop runs at.
struct SyncPoint {
  IntTime now = 0;        ///< the current tick
  IntTime next_sync = 0;  ///< the next sync point (a woken particle ends its step there)
  double tick = 0;        ///< length of one tick in physical time (comoving: d ln a / H(a))
  Expansion cosmo;        ///< a and H at `now` (a = 1, H = 0 without comoving integration)
};

/// The time-step limiter's settings (WakeUpFactor, TimeBinNeighbourMaxDelta).
struct WakeUpSettings {
  double wake_factor = 4.1;  ///< 0: no wake-ups
  int max_bin_delta = 2;
};

/// The local gas tree (with H) and every rank's gas extent, for one pair loop.
struct GasTree {
  tree::Octree<kDim> tree;
  mpi::DomainExtents extents;
  bool built = false;  ///< whether `tree` was built (a loop that replays lists may skip it)
  double seconds = 0;  ///< wall time of the build and the extents (this rank)

  /// Collective: gather the extents; build the tree over the local gas if with_tree.
  static GasTree make(const mpi::Communicator& comm, const Box& box,
                      const particles::ParticleStore& p, bool with_tree = true) {
    const auto t0 = std::chrono::steady_clock::now();
    GasTree g;
    const std::size_t n_gas = p.n_gas();
    if (with_tree) {
      g.tree.build(p.pos.data(), n_gas, box);
      g.tree.update_hmax(p.hsml.data());
      g.built = true;
    }
    std::vector<Vec3> gas_pos(p.pos.begin(), p.pos.begin() + n_gas);
    g.extents = mpi::DomainExtents::gather(comm, gas_pos, &p.hsml, box);
    g.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return g;
  }
};

/// Whether inactive partner j must wake up for a pair with signal speed vsig whose query
/// starts a step in bin a_bin (see the file comment).
inline bool needs_wake_up(const particles::ParticleStore& p, std::size_t j, double vsig, int a_bin,
                          const SyncPoint& sp, const WakeUpSettings& s) {
  return s.wake_factor > 0 && p.ti_end[j] > sp.next_sync &&
         (vsig > s.wake_factor * p.vsig_max[j] || p.time_bin[j] > a_bin + s.max_bin_delta);
}

/// Queries of one wave of a threaded pair loop: the partners' shares of a wave are kept until it
/// ends (about 2 kB per query with 16 pairs), then applied.
inline constexpr std::size_t kPairWave = 4096;
/// Partners per block when a wave's shares are dealt out to the threads (a whole number of cache
/// lines of every column that apply() writes).
inline constexpr std::size_t kApplyBlock = 64;

/// Run a symmetric pair loop over the active gas (collective; mpi::import_export's contract), on
/// the rank's threads:
///  - make(i) -> Query: pack target i; Query has .pos, .radius, .id and .sched (StepSchedule);
///  - neighbours(query, search, f): call f(j, dx, r2) for the candidate partners: search(f) runs
///    the symmetric search of the gas tree (grouped with the nearby queries,
///    tree/grouped_search.hpp), or the caller replays a list;
///  - pair(query, j, j_active, dx, r2, result, share, thread) -> double: evaluate one pair, add
///    the query's part to result and the partner's to share (a Partner, value-initialised);
///    returns the pair's signal speed for the wake-up test, or a negative value for a pair that
///    gives the partner nothing (no share, no wake-up test); thread: the calling thread's number
///    (0 .. threads::count() - 1), for per-thread counters;
///  - apply(j, share): add a partner's share to local particle j;
///  - merge(i, result): fold a result into target i.
/// pair() may run on several threads at once: it writes only result, share and its thread's
/// data, and reads nothing that apply() or merge() change. The queries are evaluated in waves of
/// kPairWave; at the end of a wave its shares are applied in query order (pair order within a
/// query), so every particle's sums are those of a serial loop whatever the number of threads.
/// The shares are applied on threads too: the partners are dealt out to the threads in blocks of
/// kApplyBlock local indices, so apply(j, ...) runs on one thread for a given j.
template <class Query, class Result, class Partner, class MakeQuery, class Neighbours, class Pair,
          class Apply, class Merge>
void for_each_active_pair(const mpi::Communicator& comm, const GasTree& gas, const Box& box,
                          particles::ParticleStore& p, const std::vector<std::size_t>& active,
                          const SyncPoint& sp, const WakeUpSettings& wake, MakeQuery make,
                          Neighbours neighbours, Pair pair, Apply apply, Merge merge) {
  struct Share {
    std::size_t j;
    Partner share;
    bool wake;  // inactive j to be woken (the step is cut short after the loop)
  };
  // shares[thread * n_threads + range]: what a thread's pairs give the partners of one range
  // (range = (j / kApplyBlock) mod n_threads), in the thread's query order. The blocks are dealt
  // out in turn: a wave's queries lie close together, and so do their partners, so halves of the
  // local indices left one thread to apply nearly every share of a wave (docs/benchmarks.md).
  const auto n_threads = static_cast<std::size_t>(threads::count());
  std::vector<threads::Padded<std::vector<Share>>> shares(n_threads * n_threads);
  // One thread applies each share at once: the same operations in the same order as the records
  // (pair() reads nothing apply() changes), without keeping them.
  const bool serial = n_threads == 1;
  auto one = [&](const Query& a, auto&& search, int thread) {
    Result res;
    threads::Padded<std::vector<Share>>* out = shares.data() + std::size_t(thread) * n_threads;
    const bool a_active = a.sched.end == sp.now;
    const int a_bin = time::bin_of_step(a.sched.end_new - sp.now);  // its new step's bin
    neighbours(a, search, [&](std::size_t j, const Vec3& dx, double r2) {
      if (p.id[j] == a.id || r2 == 0) return;
      const bool j_active = p.ti_end[j] == sp.now;
      // Each pair once: an active pair by its lower ID, a mixed pair by the active side.
      if (j_active && a_active && p.id[j] < a.id) return;
      Partner share{};
      const double vsig = pair(a, j, j_active, dx, r2, res, share, thread);
      if (vsig < 0) return;
      const bool woken = !j_active && needs_wake_up(p, j, vsig, a_bin, sp, wake);
      if (serial) {
        apply(j, share);
        if (woken) p.wake_flag[j] = 1;  // pair_schedule.hpp
      } else {
        out[(j / kApplyBlock) % n_threads].value.push_back({j, share, woken});
      }
    });
    return res;
  };
  mpi::import_export<Query, Result>(
      comm, gas.extents, box, active, make,
      [&](const Query* q, std::size_t n, Result* results) {
        const std::vector<std::size_t> starts = tree::group_starts<kDim>(q, n);
        const std::size_t n_groups = starts.size() - 1;
        for (std::size_t g0 = 0, g1 = 0; g0 < n_groups; g0 = g1) {
          while (g1 < n_groups && starts[g1] - starts[g0] < kPairWave) ++g1;
          tree::visit_groups_parallel<true>(gas.tree, q, starts, g0, g1,
                                            [&](std::size_t t, auto&& search, int thread) {
                                              results[t] = one(q[t], search, thread);
                                            });
          if (serial) continue;
        // Range by range on threads; within a range thread order, i.e. query order.
#pragma omp parallel for schedule(static)
          for (std::size_t range = 0; range < n_threads; ++range)
            for (std::size_t thread = 0; thread < n_threads; ++thread) {
              std::vector<Share>& list = shares[thread * n_threads + range].value;
              for (const Share& s : list) {
                apply(s.j, s.share);
                if (s.wake) p.wake_flag[s.j] = 1;  // pair_schedule.hpp
              }
              list.clear();
            }
        }
      },
      merge, /*symmetric=*/true);
}

}  // namespace gadfly::hydro
