// Moving particles to the owners of their keys: the full decomposition, the exchange after a
// drift, and the deterministic local order (gas first, key, ID).
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "gadfly/base/error.hpp"
#include "gadfly/base/threads.hpp"
#include "gadfly/domain/decomposition.hpp"
#include "gadfly/mpi/exchange_plan.hpp"

namespace gadfly::domain {

namespace {

struct SortEntry {
  PeanoKey key;
  ParticleId id;
  std::size_t index;
  bool operator<(const SortEntry& o) const { return key != o.key ? key < o.key : id < o.id; }
};

// Sort idx[begin, end) by (key, id). IDs are unique, so the order is total and every sorting
// algorithm gives the same result. After a drift the order is nearly that of the last step: an
// insertion sort finishes it in O(n) moves; beyond 8 moves per particle on average std::sort
// takes over (a new decomposition, large displacements).
template <class KeyOf, class IdOf>
void sort_by_key_id(std::vector<std::size_t>& idx, std::size_t begin, std::size_t end, KeyOf key,
                    IdOf id) {
  std::vector<SortEntry> e(end - begin);
  for (std::size_t k = 0; k < e.size(); ++k) {
    const std::size_t c = idx[begin + k];
    e[k] = {key(c), id(c), c};
  }
  const std::size_t budget = 8 * e.size();
  std::size_t moves = 0;
  for (std::size_t k = 1; k < e.size() && moves <= budget; ++k) {
    const SortEntry x = e[k];
    std::size_t m = k;
    for (; m > 0 && x < e[m - 1] && moves <= budget; --m, ++moves) e[m] = e[m - 1];
    e[m] = x;
  }
  if (moves > budget) threads::sort_total(e, std::less<SortEntry>());  // still a permutation
  for (std::size_t k = 0; k < e.size(); ++k) idx[begin + k] = e[k].index;
}

}  // namespace

std::vector<std::size_t> local_order(const std::vector<PeanoKey>& key,
                                     const std::vector<ParticleId>& id, std::size_t n_gas) {
  std::vector<std::size_t> order(key.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto k = [&](std::size_t i) { return key[i]; };
  auto d = [&](std::size_t i) { return id[i]; };
  sort_by_key_id(order, 0, n_gas, k, d);
  sort_by_key_id(order, n_gas, order.size(), k, d);
  return order;
}

BalanceReport Decomposition::decompose(const mpi::Communicator& comm, const Box& box,
                                       particles::ParticleStore& store) {
  // Open axes: the key grid spans the particles' global extent (min/max are exact, so the grid
  // is the same whatever the number of ranks).
  const double inf = std::numeric_limits<double>::infinity();
  Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
  for (const Vec3& p : store.pos)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], p[d]);
      hi[d] = std::max(hi[d], p[d]);
    }
  comm.allreduce(lo.data(), 3, mpi::Op::Min);
  comm.allreduce(hi.data(), 3, mpi::Op::Max);
  for (int d = 0; d < 3; ++d)
    if (!std::isfinite(lo[d]) || !std::isfinite(hi[d])) lo[d] = hi[d] = 0.0;  // no particles
  grid_ = KeyGrid::make(box, lo, hi, params_.open_box_pad);
  store.key = compute_keys(grid_, store.pos);
  find_splits(comm, store);
  const std::uint64_t moved = redistribute(comm, store);
  BalanceReport rep = balance(comm, store);
  rep.n_moved = moved;
  return rep;
}

BalanceReport Decomposition::exchange_after_drift(const mpi::Communicator& comm,
                                                  particles::ParticleStore& store) {
  if (splits_.size() != static_cast<std::size_t>(comm.size()) + 1)
    GADFLY_FATAL("exchange_after_drift before decompose (or with another number of ranks)");
  store.key = compute_keys(grid_, store.pos);
  const std::uint64_t moved = redistribute(comm, store);
  BalanceReport rep = balance(comm, store);
  rep.n_moved = moved;
  return rep;
}

std::uint64_t Decomposition::redistribute(const mpi::Communicator& comm,
                                          particles::ParticleStore& store) {
  const int n_ranks = comm.size(), me = comm.rank();
  const std::size_t n = store.size(), n_gas = store.n_gas();
  // Particles that stay are not sent; leavers are listed in increasing index order, so the gas
  // among them come first in every destination block.
  std::vector<std::size_t> stay, leave;
  stay.reserve(n);
  std::vector<int> leave_dest;
  std::vector<std::size_t> gas_send(n_ranks, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int r = owner(store.key[i]);
    if (r == me) {
      stay.push_back(i);
    } else {
      leave.push_back(i);
      leave_dest.push_back(r);
      if (i < n_gas) ++gas_send[r];
    }
  }
  const mpi::ExchangePlan plan(comm, leave, leave_dest);
  const std::vector<std::size_t> gas_recv = comm.alltoall_counts(gas_send);
  const std::size_t n_stay = stay.size();
  const std::size_t n_stay_gas = std::lower_bound(stay.begin(), stay.end(), n_gas) - stay.begin();

  // Combined index space: c < n_stay is old particle stay[c]; c >= n_stay is received particle
  // c - n_stay, which is gas if it is among the first gas_recv[s] of its source block s. gidx[c]
  // is the position of a gas particle in the combined gas-column space (stayers, then received
  // gas in source order), or npos.
  const std::size_t n_comb = n_stay + plan.n_recv();
  constexpr std::size_t npos = ~std::size_t(0);
  std::vector<std::size_t> gidx(n_comb, npos);
  for (std::size_t c = 0; c < n_stay_gas; ++c) gidx[c] = c;
  std::size_t next_gas = n_stay_gas;
  for (int s = 0; s < n_ranks; ++s)
    for (std::size_t o = 0; o < gas_recv[s]; ++o)
      gidx[n_stay + plan.recv_displs()[s] + o] = next_gas++;
  const std::size_t new_n_gas = next_gas;

  std::vector<std::size_t> order;
  order.reserve(n_comb);
  for (std::size_t c = 0; c < n_comb; ++c)
    if (gidx[c] != npos) order.push_back(c);
  for (std::size_t c = 0; c < n_comb; ++c)
    if (gidx[c] == npos) order.push_back(c);
  {
    const std::vector<PeanoKey> rkey = plan.exchange(store.key);
    const std::vector<ParticleId> rid = plan.exchange(store.id);
    auto key = [&](std::size_t c) { return c < n_stay ? store.key[stay[c]] : rkey[c - n_stay]; };
    auto id = [&](std::size_t c) { return c < n_stay ? store.id[stay[c]] : rid[c - n_stay]; };
    sort_by_key_id(order, 0, new_n_gas, key, id);
    sort_by_key_id(order, new_n_gas, n_comb, key, id);
  }

  // Nothing left or came and the order is kept (one rank, most steps): the columns stay as
  // they are (the exchanges below are collective and still run).
  bool kept = leave.empty() && plan.n_recv() == 0;
  for (std::size_t k = 0; kept && k < n_comb; ++k) kept = order[k] == k;

  // Move and reorder one column at a time, so at most one column is in flight.
  store.for_each_column([&](const char*, auto& column) {
    using Column = std::decay_t<decltype(column)>;
    const Column recv = plan.exchange(column);
    if (kept) return;
    Column out(n_comb);
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < n_comb; ++k) {
      const std::size_t c = order[k];
      out[k] = c < n_stay ? column[stay[c]] : recv[c - n_stay];
    }
    column.swap(out);
  });
  store.for_each_gas_column([&](const char*, auto& column) {
    using Column = std::decay_t<decltype(column)>;
    std::vector<std::size_t> counts;
    const Column recv = plan.exchange_prefix(column, n_gas, counts);
    if (kept) return;
    Column out(new_n_gas);
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < new_n_gas; ++k) {
      const std::size_t g = gidx[order[k]];
      out[k] = g < n_stay_gas ? column[stay[g]] : recv[g - n_stay_gas];
    }
    column.swap(out);
  });
  return comm.sum(static_cast<std::uint64_t>(leave.size()));
}

}  // namespace gadfly::domain
