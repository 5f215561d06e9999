/// @file decomposition.hpp  Cost-balanced domain decomposition along the Peano-Hilbert curve.
///
/// Every rank owns one contiguous key range [split(r), split(r+1)); ranges are ordered by rank
/// and cover the whole key space. The split points come from a global top-level tree: key
/// intervals (aligned Peano-Hilbert cells) are refined until no leaf holds more than a small
/// fraction of one rank's share of count or cost, then the leaf sequence is cut so that each
/// rank gets about 1/N of the cost while no rank gets more than (1 + slack) x the mean count.
/// Costs enter as integer weights, so every sum is exact and the split depends only on the
/// global particle set and the number of ranks, not on how the particles were distributed.
///
/// After the split every particle (all columns of the ParticleStore, gas-only columns for gas)
/// moves to its owner, column by column, and each rank sorts its particles by (gas first, key,
/// ID), so the global sequence read in rank order is the key order of all gas followed, on
/// every rank, by the key order of the rest.
#pragma once

#include <cstdint>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/domain/peano.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace gadfly::domain {

/// Parameters of the decomposition.
struct DomainParams {
  double slack = 0.1;                ///< no rank gets more than (1 + slack) x the mean count
  double imbalance_tolerance = 0.1;  ///< rebalance when max/mean cost exceeds 1 + tolerance
  double leaf_fraction = 1.0 / 32;   ///< top-level leaves hold at most this share of one rank
  double open_box_pad = 0.01;        ///< margin of the key grid around an open box's particles
};

/// Balance figures after a decomposition or exchange, for domain.txt.
struct BalanceReport {
  std::uint64_t n_total = 0;     ///< particles on all ranks
  std::uint64_t max_count = 0;   ///< largest local count
  double mean_count = 0.0;       ///< n_total / ranks
  double count_imbalance = 1.0;  ///< max_count / mean_count
  double total_cost = 0.0;       ///< sum of ParticleStore::cost over all ranks
  double max_cost = 0.0;         ///< largest local cost
  double cost_imbalance = 1.0;   ///< max/mean cost (the count figure if all costs are zero)
  std::size_t n_leaves = 0;      ///< top-level leaves of the last split
  std::uint64_t n_moved = 0;     ///< particles that changed rank in the last exchange
};

/// A leaf of the global top-level tree: the key interval [begin, begin + size).
struct TopLeaf {
  PeanoKey begin = 0;        ///< first key
  PeanoKey size = 0;         ///< number of keys (a power of two)
  std::uint64_t count = 0;   ///< particles inside, all ranks
  std::uint64_t weight = 0;  ///< integer cost weight inside, all ranks
};

/// Owns the split points and the key grid; moves particles to their owners.
class Decomposition {
 public:
  /// A decomposition with the given parameters (no split yet: everything on rank 0).
  explicit Decomposition(DomainParams params = {});

  /// Full decomposition (collective): key grid, keys, new split points, exchange of all
  /// particles to their owners, local sort by (gas first, key, ID). Returns balance figures.
  BalanceReport decompose(const mpi::Communicator& comm, const Box& box,
                          particles::ParticleStore& store);
  /// After a drift (collective): recompute keys on the same grid, send particles whose key left
  /// this rank's range to the owner of their key (split points unchanged), re-sort locally.
  BalanceReport exchange_after_drift(const mpi::Communicator& comm,
                                     particles::ParticleStore& store);
  /// Balance figures of the current local particles (collective).
  BalanceReport balance(const mpi::Communicator& comm, const particles::ParticleStore& store) const;
  /// True on all ranks if force is set on any rank or max/mean cost exceeds 1 + tolerance
  /// (collective).
  bool needs_rebalance(const mpi::Communicator& comm, const particles::ParticleStore& store,
                       bool force = false) const;

  /// Rank owning key (the last rank whose range starts at or below it).
  /// What later exchanges and balance tests use (restart files): the key grid, the splits and
  /// the top-level leaves; restore() takes a state saved with the same number of ranks.
  struct State {
    KeyGrid grid;
    std::vector<PeanoKey> splits;
    std::vector<TopLeaf> leaves;
  };
  State state() const { return {grid_, splits_, leaves_}; }
  void restore(State s) {
    grid_ = s.grid;
    splits_ = std::move(s.splits);
    leaves_ = std::move(s.leaves);
  }

  int owner(PeanoKey key) const;
  /// Split points: rank r owns [splits()[r], splits()[r+1]); size ranks + 1.
  const std::vector<PeanoKey>& splits() const { return splits_; }
  /// The key grid of the last decomposition.
  const KeyGrid& grid() const { return grid_; }
  /// Leaves of the global top-level tree of the last decomposition, in key order.
  const std::vector<TopLeaf>& leaves() const { return leaves_; }
  /// The parameters.
  const DomainParams& params() const { return params_; }

 private:
  void find_splits(const mpi::Communicator& comm, const particles::ParticleStore& store);
  std::uint64_t redistribute(const mpi::Communicator& comm, particles::ParticleStore& store);

  DomainParams params_;
  KeyGrid grid_;
  std::vector<PeanoKey> splits_;
  std::vector<TopLeaf> leaves_;
};

/// Integer weights of the particles' costs for exact global sums: cost / max_cost scaled to
/// 2^20 (at least 1 for a positive cost); all ones if every cost on every rank is zero
/// (collective).
std::vector<std::uint64_t> cost_weights(const mpi::Communicator& comm,
                                        const std::vector<float>& cost);

/// Cut a key-ordered leaf sequence into n_ranks contiguous pieces: piece r ends at the leaf
/// boundary whose cumulative weight is closest to r/n of the total while every piece holds at
/// most cap particles when the leaves allow it. Returns the n_ranks + 1 boundary indices;
/// blocking (if given) lists the leaves too coarse to cut within the ceiling (refine and retry).
std::vector<std::size_t> cut_leaves(const std::vector<TopLeaf>& leaves, int n_ranks,
                                    std::uint64_t cap,
                                    std::vector<std::size_t>* blocking = nullptr);

/// Local order (gas first, then key, then ID): new particle k is old particle order[k].
std::vector<std::size_t> local_order(const std::vector<PeanoKey>& key,
                                     const std::vector<ParticleId>& id, std::size_t n_gas);

}  // namespace gadfly::domain
