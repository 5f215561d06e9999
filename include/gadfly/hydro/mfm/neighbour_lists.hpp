/// @file neighbour_lists.hpp  Neighbour lists that the MFM gradient loop records and the
/// limiter pass and the flux loop of the same sync point replay instead of walking the tree.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gadfly/base/types.hpp"
#include "gadfly/tree/geometry.hpp"
#include "gadfly/tree/octree.hpp"

namespace gadfly::hydro::mfm {

/// Neighbour lists of this rank's active particles, filled by the gradient loop's symmetric walk
/// (all j != i with r_ij < max(H_i, H_j), in walk order) and read by the AREPO/TVD limiter pass
/// and the flux loop of the same sync point: positions and H do not change in between, so the
/// flux loop visits exactly the pairs, in the order, a fresh walk would, with dx and r2 from the
/// same arithmetic, and saves one tree walk per active particle. Queries imported from other ranks
/// still walk. Memory: 4 bytes per pair, about 180 bytes per active particle with 32 neighbours in
/// 3D.
struct NeighbourLists {
  IntTime time = -1;                 ///< sync point of the lists (-1: none)
  std::size_t n_gas = 0;             ///< local gas count they were built for
  std::vector<std::size_t> target;   ///< the active particles, in the order given
  std::vector<std::uint32_t> begin;  ///< per target: first entry in `index`; begin[n] = size
  std::vector<std::uint32_t> index;  ///< neighbour j (local index)
  /// Whether the lists belong to this sync point and these targets.
  bool valid_for(IntTime now, std::size_t gas, const std::vector<std::size_t>& active) const {
    return time == now && n_gas == gas && target == active;
  }
};

/// Call f(j, dx, r2) for the listed pairs of target `slot` (dx = x - x_j to the nearest image
/// of the run's box, components >= D zero, as the walk computes it).
template <int D = kDim, class F>
void replay_list(const tree::PeriodicWrap& wrap, const NeighbourLists& lists, std::uint32_t slot,
                 const Vec3* pos, const Vec3& x, F&& f) {
  Vec3 dx{0.0, 0.0, 0.0};
  const std::uint32_t end = lists.begin[slot + 1];
  for (std::uint32_t k = lists.begin[slot]; k < end; ++k) {
    const std::size_t j = lists.index[k];
    double r2 = 0.0;
    for (int a = 0; a < D; ++a) {
      dx[a] = wrap.wrap(x[a] - pos[j][a], a);
      r2 += dx[a] * dx[a];
    }
    f(j, static_cast<const Vec3&>(dx), r2);
  }
}

/// Call f(j, dx, r2) for the pairs of a query: from the list of target `slot` when use_list
/// (dx = x - x_j to the nearest image of the run's box (wrap), components >= D zero, as the walk
/// computes it), else by the symmetric walk of the tree.
template <int D, class F>
void for_each_listed_or_walk(const tree::Octree<D>& tree, const tree::PeriodicWrap& wrap,
                             const NeighbourLists& lists, bool use_list, std::uint32_t slot,
                             const Vec3* pos, const Vec3& x, double H, F&& f) {
  if (use_list)
    replay_list<D>(wrap, lists, slot, pos, x, f);
  else
    tree.for_each_symmetric(x, H, f);
}

}  // namespace gadfly::hydro::mfm
