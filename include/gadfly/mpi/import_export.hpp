/// @file import_export.hpp  The tree-walk import/export engine (DESIGN.md 6.3).
///
/// A loop "for every target particle i: find its neighbours on all ranks and combine" is written
/// once as three callables and handed to import_export():
///
///   make(i)        -> Query     pack target i (Query has .pos (Vec3) and .radius (double))
///   eval(query)    -> Result    evaluate a query against the local particles / tree; it may
///                               update the local particles it touches (symmetric loops)
///   or eval(queries, n, results) evaluate n queries in order at once (a batch: a round's local
///                               queries, then its imported ones), so that nearby queries can
///                               share one tree walk (tree/grouped_search.hpp)
///   merge(i, res)               fold one result into target i
///
/// Contract (what callers may rely on):
///  - Query and Result are trivially copyable; they travel as bytes.
///  - make(i) is called exactly once per target for a per-query eval(). The same Query is
///    evaluated locally and exported, so merge() may change what make() reads. With a batch
///    eval() make() runs on the rank's threads and may run again for a target that a round's
///    budget left to the next round (its first Query is dropped): it must only read.
///  - eval() is called once for the query of every target on its own rank, and once on every
///    other rank r that the query reaches according to DomainExtents::ranks_reached (gather:
///    the rank's particle box is within .radius of .pos; symmetric: within max(.radius, hmax_r)
///    where hmax_r is the rank's largest smoothing length), with periodic nearest images.
///    eval() is never called for a remote query on a rank that the query cannot reach, nor on
///    empty ranks. eval() must handle periodic wrapping itself.
///  - merge(i, ·) is called once with the local result, then once per reached remote rank in
///    increasing rank order, so a floating-point accumulation is deterministic for a given
///    decomposition.
///  - Per round, targets are processed in the order given. On each rank eval() runs first for
///    the round's local targets, then for the imported queries in source-rank order (and, per
///    source, in that rank's target order), so updates of touched particles are deterministic.
///    A per-query eval() runs right after each make(); a batch eval() after all the round's
///    make() calls (make() must not read what eval() changes).
///  - Work is split into rounds so that this rank's export buffers (queries + results +
///    bookkeeping) stay below budget_bytes / n_ranks and therefore every import buffer below
///    budget_bytes; a round always takes at least one target. All ranks loop until every rank
///    is done, so the call is collective even for ranks without targets.
///  - eval() and merge() must not call collective operations.
#pragma once

#include <algorithm>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/base/types.hpp"
#include "gadfly/mpi/communicator.hpp"

namespace gadfly::mpi {

/// Tight bounding box of one rank's local particles and their largest smoothing length.
struct RankExtent {
  Vec3 lo{0, 0, 0};   ///< lower corner of the particles' bounding box
  Vec3 hi{0, 0, 0};   ///< upper corner
  double hmax = 0.0;  ///< largest smoothing length (0 if none given)
  int empty = 1;      ///< 1 if the rank holds no particles
};

/// Squared nearest-image distance from point x to the axis-aligned box [lo, hi] (0 inside);
/// periodic axes of box wrap, open axes do not. Only the first kDim axes count.
double distance2_to_extent(const Box& box, const RankExtent& ext, const Vec3& x);

/// Every rank's extent, allgathered: which ranks a query can reach.
class DomainExtents {
 public:
  /// Collective: gather the bounding box of positions and the max of *hsml (nullptr: no
  /// smoothing lengths, hmax = 0) from every rank. The box is kept for nearest images.
  static DomainExtents gather(const Communicator& comm, const std::vector<Vec3>& positions,
                              const std::vector<double>* hsml, const Box& box);

  /// Fill out with the other ranks (increasing order) whose particles may lie within radius of
  /// center (gather) or whose particles' kernels may reach center (symmetric: distance below
  /// max(radius, hmax_r)). This rank and empty ranks are never listed. Conservative: a rank on
  /// the boundary (distance == radius) is listed.
  void ranks_reached(const Vec3& center, double radius, bool symmetric,
                     std::vector<int>& out) const;
  /// True if a query at center with radius can reach rank r's particles (r may be this rank).
  bool reaches(int r, const Vec3& center, double radius, bool symmetric) const;

  /// Extent of each rank.
  const std::vector<RankExtent>& extents() const { return extents_; }
  /// The box given to gather().
  const Box& box() const { return box_; }
  /// The rank that gathered these extents.
  int self() const { return self_; }

 private:
  std::vector<RankExtent> extents_;
  Box box_;
  int self_ = 0;
};

/// Default buffer budget of one import_export call, bytes on each rank.
inline constexpr std::size_t kDefaultImportExportBytes = std::size_t(256) << 20;

/// The engine behind import_export() (below), with the ranks a query reaches given by the
/// caller: route(query, ranks) fills ranks with the other ranks the query must visit, in increasing
/// order, without this rank (the gravity walk routes by the top-level tree nodes a particle has to
/// open).
template <class Query, class Result, class MakeQuery, class Route, class Evaluate, class Merge>
void import_export_routed(const Communicator& comm, const std::vector<std::size_t>& targets,
                          MakeQuery make, Route route, Evaluate eval, Merge merge,
                          std::size_t budget_bytes = kDefaultImportExportBytes) {
  static_assert(std::is_trivially_copyable_v<Query>, "Query must be trivially copyable");
  static_assert(std::is_trivially_copyable_v<Result>, "Result must be trivially copyable");
  constexpr bool kBatch = std::is_invocable_v<Evaluate&, const Query*, std::size_t, Result*>;
  const int n_ranks = comm.size();
  // Bytes one exported query costs this rank: the query and result copies plus bookkeeping.
  constexpr std::size_t kExportBytes = sizeof(Query) + sizeof(Result) + 2 * sizeof(std::size_t);
  const std::size_t export_budget = budget_bytes / static_cast<std::size_t>(n_ranks);

  std::vector<Query> queries;          // this round's targets' queries
  std::vector<Result> local_results;   // and their local results
  std::vector<std::size_t> first_exp;  // per round target: first entry in exp_rank
  std::vector<int> exp_rank;           // exports in target order, ranks increasing per target
  std::vector<int> reached;
  std::size_t next = 0;
  while (comm.any(next < targets.size())) {
    // 1. Pack queries of this round's targets, evaluate them locally, list the exports.
    queries.clear();
    local_results.clear();
    first_exp.clear();
    exp_rank.clear();
    std::size_t used = 0;
    // Route q and book its exports, unless they would overflow the budget of a round that
    // already holds a query.
    auto admit = [&](const Query& q, bool first) {
      route(q, reached);
      if (!first && used + reached.size() * kExportBytes > export_budget) return false;
      first_exp.push_back(exp_rank.size());
      exp_rank.insert(exp_rank.end(), reached.begin(), reached.end());
      used += reached.size() * kExportBytes + sizeof(Query) + sizeof(Result);
      return true;
    };
    if constexpr (kBatch) {
      // make() on threads for as many targets as the budget can take (each costs at least
      // sizeof(Query) + sizeof(Result)), then the routes in order: the same round as below.
      const std::size_t fit = export_budget / (sizeof(Query) + sizeof(Result)) + 1;
      const std::size_t chunk = std::min(targets.size() - next, fit);
      queries.resize(chunk);
      const std::size_t* chunk_targets = targets.data() + next;
#pragma omp parallel for schedule(static)
      for (std::size_t t = 0; t < chunk; ++t) queries[t] = make(chunk_targets[t]);
      std::size_t taken = 0;
      while (taken < chunk && (taken == 0 || used < export_budget) &&
             admit(queries[taken], taken == 0))
        ++taken;
      queries.resize(taken);
      next += taken;
    } else {
      while (next < targets.size() && (queries.empty() || used < export_budget)) {
        const Query q = make(targets[next]);
        if (!admit(q, queries.empty())) break;
        queries.push_back(q);
        local_results.push_back(eval(q));
        ++next;
      }
    }
    first_exp.push_back(exp_rank.size());
    if constexpr (kBatch) {
      local_results.resize(queries.size());
      eval(static_cast<const Query*>(queries.data()), queries.size(), local_results.data());
    }

    // 2. Send buffer grouped by destination rank (target order inside a block).
    std::vector<std::size_t> send_counts(n_ranks, 0), send_displs(n_ranks, 0);
    for (int r : exp_rank) ++send_counts[r];
    for (int r = 1; r < n_ranks; ++r) send_displs[r] = send_displs[r - 1] + send_counts[r - 1];
    std::vector<std::size_t> slot(exp_rank.size());  // export entry -> position in send buffer
    std::vector<Query> send(exp_rank.size());
    {
      std::vector<std::size_t> fill = send_displs;
      for (std::size_t t = 0; t + 1 < first_exp.size(); ++t)
        for (std::size_t e = first_exp[t]; e < first_exp[t + 1]; ++e) {
          slot[e] = fill[exp_rank[e]]++;
          send[slot[e]] = queries[t];
        }
    }

    // 3. Import, evaluate in source-rank order, return the results to their senders.
    std::vector<std::size_t> recv_counts;
    std::vector<Query> imported = comm.alltoallv(send, send_counts, recv_counts);
    std::vector<Query>().swap(send);
    std::vector<Result> answers;
    if constexpr (kBatch) {
      answers.resize(imported.size());
      eval(static_cast<const Query*>(imported.data()), imported.size(), answers.data());
    } else {
      answers.reserve(imported.size());
      for (const Query& q : imported) answers.push_back(eval(q));
    }
    std::vector<Query>().swap(imported);
    std::vector<std::size_t> back_counts;
    std::vector<Result> returned = comm.alltoallv(answers, recv_counts, back_counts);

    // 4. Merge: local result first, then remote ranks in increasing rank order.
    for (std::size_t t = 0; t + 1 < first_exp.size(); ++t) {
      const std::size_t i = targets[next - queries.size() + t];
      merge(i, local_results[t]);
      for (std::size_t e = first_exp[t]; e < first_exp[t + 1]; ++e) merge(i, returned[slot[e]]);
    }
  }
}

/// Run a tree-walk loop over targets with export to, evaluation on, and results from the other
/// ranks (collective; see the contract at the top of this file).
template <class Query, class Result, class MakeQuery, class Evaluate, class Merge>
void import_export(const Communicator& comm, const DomainExtents& extents, const Box& box,
                   const std::vector<std::size_t>& targets, MakeQuery make, Evaluate eval,
                   Merge merge, bool symmetric,
                   std::size_t budget_bytes = kDefaultImportExportBytes) {
  (void)box;  // the extents carry the same box; kept in the signature for the callers' clarity
  import_export_routed<Query, Result>(
      comm, targets, make,
      [&](const Query& q, std::vector<int>& ranks) {
        extents.ranks_reached(q.pos, q.radius, symmetric, ranks);
      },
      eval, merge, budget_bytes);
}

}  // namespace gadfly::mpi
