/// @file grouped_search.hpp  Queries in groups that share one tree walk (GADGET-4's grouped
/// walks), optionally on threads: consecutive queries of a batch (in Peano-Hilbert order, so
/// close in space) form a group; the group's leaves are collected by one walk, and each query
/// then tests only those (Octree::collect_group). The callbacks are the ungrouped searches', so
/// the results are bitwise the same.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include "gadfly/base/threads.hpp"
#include "gadfly/base/types.hpp"
#include "gadfly/tree/octree.hpp"

namespace gadfly::tree {

/// Largest number of queries in a group (measured: docs/benchmarks.md, "Grouped walks").
inline constexpr std::size_t kGroupSize = 16;
/// Largest side of a group's bounding box, in units of its smallest search radius: beyond it the
/// leaves that the group collects for its farthest members cost more than the walks they save.
inline constexpr double kGroupExtent = 2.0;

namespace detail {

/// The end of the group that starts at query t0: the next queries while the group stays compact.
template <int Dim, class Query>
std::size_t group_end(const Query* q, std::size_t n, std::size_t t0) {
  Vec3 lo = q[t0].pos, hi = q[t0].pos;
  double h_min = q[t0].radius;
  std::size_t t1 = t0 + 1;
  for (; t1 < n && t1 - t0 < kGroupSize; ++t1) {
    Vec3 l = lo, h = hi;
    double side = 0.0;
    for (int a = 0; a < Dim; ++a) {
      l[a] = std::min(l[a], q[t1].pos[a]);
      h[a] = std::max(h[a], q[t1].pos[a]);
      side = std::max(side, h[a] - l[a]);
    }
    const double hm = std::min(h_min, q[t1].radius);
    if (side > kGroupExtent * hm) break;
    lo = l, hi = h, h_min = hm;
  }
  return t1;
}

/// Visit the queries [t0, t1) of one group in order (see for_each_grouped).
template <bool kSymmetric, int Dim, class Query, class Visit>
void visit_group(const Octree<Dim>& tree, const Query* q, std::size_t t0, std::size_t t1,
                 typename Octree<Dim>::Group& group, Visit& visit) {
  std::array<Vec3, kGroupSize> x;
  std::array<double, kGroupSize> H;
  bool collected = false;
  for (std::size_t t = t0; t < t1; ++t) {
    auto search = [&](auto&& f) {
      if (!collected) {
        for (std::size_t u = t0; u < t1; ++u) {
          x[u - t0] = q[u].pos;
          H[u - t0] = q[u].radius;
        }
        tree.collect_group(x.data(), H.data(), t1 - t0, kSymmetric, group);
        collected = true;
      }
      if constexpr (kSymmetric)
        tree.for_each_symmetric(group, q[t].pos, q[t].radius, f);
      else
        tree.for_each_gather(group, q[t].pos, q[t].radius, f);
    };
    visit(t, search);
  }
}

}  // namespace detail

/// Visit the queries q[0..n) in order: visit(t, search) for each t, where search(f) runs query
/// t's search (symmetric or gather, as for_each_symmetric / for_each_gather with q[t].pos and
/// q[t].radius) through its group. A group's walk runs when a member first searches, so a visit
/// that does not search (a replayed neighbour list) costs nothing. Query has .pos and .radius.
template <bool kSymmetric, int Dim, class Query, class Visit>
void for_each_grouped(const Octree<Dim>& tree, const Query* q, std::size_t n,
                      typename Octree<Dim>::Group& group, Visit&& visit) {
  for (std::size_t t0 = 0; t0 < n;) {
    const std::size_t t1 = detail::group_end<Dim>(q, n, t0);
    detail::visit_group<kSymmetric>(tree, q, t0, t1, group, visit);
    t0 = t1;
  }
}

/// The first query of each group of q[0..n) (as for_each_grouped forms them), then n.
template <int Dim, class Query>
std::vector<std::size_t> group_starts(const Query* q, std::size_t n) {
  std::vector<std::size_t> starts;
  for (std::size_t t0 = 0; t0 < n; t0 = detail::group_end<Dim>(q, n, t0)) starts.push_back(t0);
  starts.push_back(n);
  return starts;
}

/// Visit the groups [g_begin, g_end) of starts (group_starts) on the rank's threads, one
/// contiguous block of groups per thread in thread order: visit(t, search, thread) as in
/// for_each_grouped_parallel.
template <bool kSymmetric, int Dim, class Query, class Visit>
void visit_groups_parallel(const Octree<Dim>& tree, const Query* q,
                           const std::vector<std::size_t>& starts, std::size_t g_begin,
                           std::size_t g_end, Visit&& visit) {
  const std::ptrdiff_t b = std::ptrdiff_t(g_begin), e = std::ptrdiff_t(g_end);
#pragma omp parallel
  {
    typename Octree<Dim>::Group group;
    const int thread = threads::id();
    auto visit_here = [&](std::size_t t, auto&& search) { visit(t, search, thread); };
    // schedule(static): one contiguous block of groups per thread, in thread order.
#pragma omp for schedule(static)
    for (std::ptrdiff_t g = b; g < e; ++g)
      detail::visit_group<kSymmetric>(tree, q, starts[g], starts[g + 1], group, visit_here);
  }
}

/// for_each_grouped on the rank's threads: visit(t, search, thread) with the groups shared out
/// in contiguous blocks in thread order (thread k's queries all come before thread k + 1's), so
/// per-thread buffers concatenated in thread order are in query order. visit() may run
/// concurrently for different t: it writes only what belongs to query t (or to its thread).
template <bool kSymmetric, int Dim, class Query, class Visit>
void for_each_grouped_parallel(const Octree<Dim>& tree, const Query* q, std::size_t n,
                               Visit&& visit) {
  const std::vector<std::size_t> starts = group_starts<Dim>(q, n);
  visit_groups_parallel<kSymmetric>(tree, q, starts, 0, starts.size() - 1, visit);
}

}  // namespace gadfly::tree
