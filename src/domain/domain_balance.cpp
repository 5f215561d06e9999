// Split points of the decomposition: the global top-level tree over key space and the cut of its
// leaf sequence into one contiguous, cost-balanced range per rank.
#include <algorithm>
#include <cmath>
#include <string>

#include "gadfly/base/error.hpp"
#include "gadfly/domain/decomposition.hpp"

namespace gadfly::domain {

namespace {

// Weights of one particle are at most 2^20, so a sum over 2^43 particles still fits in 64 bits.
constexpr double kWeightScale = 1048576.0;

}  // namespace

Decomposition::Decomposition(DomainParams params) : params_(params) {}

std::vector<std::uint64_t> cost_weights(const mpi::Communicator& comm,
                                        const std::vector<float>& cost) {
  double local_max = 0.0;
  for (float c : cost) local_max = std::max(local_max, static_cast<double>(c));
  const double max_cost = comm.max(local_max);
  std::vector<std::uint64_t> w(cost.size(), 1);
  if (!(max_cost > 0)) return w;
  for (std::size_t i = 0; i < cost.size(); ++i) {
    const double c = std::max(0.0, static_cast<double>(cost[i]));
    const double scaled = std::round(c / max_cost * kWeightScale);
    w[i] = c > 0 ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(scaled)) : 0;
  }
  return w;
}

void Decomposition::find_splits(const mpi::Communicator& comm,
                                const particles::ParticleStore& store) {
  const int n_ranks = comm.size();
  const PeanoKey end = key_end(grid_.dim);
  const PeanoKey fanout = grid_.dim == 2 ? 4 : 8;  // children of a square / cube (1D: 8 pieces)

  // Local keys sorted with the prefix sum of their weights: any key interval's local count and
  // weight are then two binary searches.
  std::vector<std::uint64_t> w = cost_weights(comm, store.cost);
  std::vector<std::size_t> idx(store.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(),
            [&](std::size_t a, std::size_t b) { return store.key[a] < store.key[b]; });
  std::vector<PeanoKey> keys(idx.size());
  std::vector<std::uint64_t> wsum(idx.size() + 1, 0);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    keys[k] = store.key[idx[k]];
    wsum[k + 1] = wsum[k] + w[idx[k]];
  }
  auto local_stats = [&](PeanoKey b, PeanoKey size, std::uint64_t& count, std::uint64_t& weight) {
    const auto lo = std::lower_bound(keys.begin(), keys.end(), b) - keys.begin();
    const auto hi =
        (b + size >= end ? keys.end() : std::lower_bound(keys.begin(), keys.end(), b + size)) -
        keys.begin();
    count = static_cast<std::uint64_t>(hi - lo);
    weight = wsum[hi] - wsum[lo];
  };

  std::uint64_t totals[2] = {static_cast<std::uint64_t>(keys.size()), wsum.back()};
  comm.allreduce(totals, 2, mpi::Op::Sum);
  const std::uint64_t n_total = totals[0], w_total = totals[1];
  const double f = params_.leaf_fraction / n_ranks;
  const std::uint64_t count_max = std::max<std::uint64_t>(1, std::uint64_t(f * double(n_total)));
  const std::uint64_t weight_max = std::max<std::uint64_t>(1, std::uint64_t(f * double(w_total)));

  // Refine the top-level tree level by level; every rank holds the same leaves (exact sums).
  // One round splits every leaf that `split_it` selects into its children.
  leaves_.assign(1, TopLeaf{0, end, n_total, w_total});
  auto refine = [&](auto split_it) {
    std::vector<TopLeaf> next;
    std::vector<std::size_t> fresh;  // indices in next of the new children
    for (std::size_t j = 0; j < leaves_.size(); ++j) {
      const TopLeaf& l = leaves_[j];
      if (!split_it(j)) {
        next.push_back(l);
        continue;
      }
      const PeanoKey n_child = std::min(fanout, l.size), child = l.size / n_child;
      for (PeanoKey c = 0; c < n_child; ++c) {
        fresh.push_back(next.size());
        next.push_back(TopLeaf{l.begin + c * child, child, 0, 0});
      }
    }
    std::vector<std::uint64_t> hist(2 * fresh.size());
    for (std::size_t k = 0; k < fresh.size(); ++k)
      local_stats(next[fresh[k]].begin, next[fresh[k]].size, hist[2 * k], hist[2 * k + 1]);
    comm.allreduce(hist.data(), static_cast<int>(hist.size()), mpi::Op::Sum);
    for (std::size_t k = 0; k < fresh.size(); ++k) {
      next[fresh[k]].count = hist[2 * k];
      next[fresh[k]].weight = hist[2 * k + 1];
    }
    leaves_.swap(next);
  };
  auto splittable = [&](const TopLeaf& l) { return l.size > 1 && l.count > 1; };
  auto too_big = [&](std::size_t j) {
    const TopLeaf& l = leaves_[j];
    return splittable(l) && (l.count > count_max || l.weight > weight_max);
  };
  while (true) {
    bool any = false;
    for (std::size_t j = 0; j < leaves_.size() && !any; ++j) any = too_big(j);
    if (!any) break;
    refine(too_big);
  }

  // Memory ceiling: (1 + slack) x mean, but never below the mean itself (rounded up). Where a
  // leaf is too coarse to cut inside a rank's allowed count window, refine it and cut again.
  const std::uint64_t ceil_mean = (n_total + n_ranks - 1) / n_ranks;
  const std::uint64_t cap = std::max<std::uint64_t>(
      ceil_mean, static_cast<std::uint64_t>((1.0 + params_.slack) * double(n_total) / n_ranks));
  std::vector<std::size_t> cut, blocking;
  while (true) {
    cut = cut_leaves(leaves_, n_ranks, cap, &blocking);
    std::vector<char> mark(leaves_.size(), 0);
    bool any = false;
    for (std::size_t j : blocking)
      if (splittable(leaves_[j])) {
        mark[j] = 1;
        any = true;
      }
    if (!any) break;
    refine([&](std::size_t j) { return mark[j] != 0; });
  }
  splits_.assign(n_ranks + 1, end);
  for (int r = 0; r < n_ranks; ++r)
    splits_[r] = cut[r] < leaves_.size() ? leaves_[cut[r]].begin : end;
  splits_[0] = 0;
}

std::vector<std::size_t> cut_leaves(const std::vector<TopLeaf>& leaves, int n_ranks,
                                    std::uint64_t cap, std::vector<std::size_t>* blocking) {
  if (blocking) blocking->clear();
  const std::size_t n_leaves = leaves.size();
  std::vector<std::uint64_t> cc(n_leaves + 1, 0), wc(n_leaves + 1, 0);
  for (std::size_t j = 0; j < n_leaves; ++j) {
    cc[j + 1] = cc[j] + leaves[j].count;
    wc[j + 1] = wc[j] + leaves[j].weight;
  }
  const std::uint64_t n_total = cc.back();
  const unsigned __int128 w_total = wc.back();
  std::vector<std::size_t> cut(n_ranks + 1, n_leaves);
  cut[0] = 0;
  for (int r = 1; r < n_ranks; ++r) {
    const std::size_t prev = cut[r - 1];
    const std::uint64_t c_prev = cc[prev];
    // The remaining ranks must be able to hold the rest: a lower bound on this boundary's count.
    const unsigned __int128 rest = static_cast<unsigned __int128>(n_ranks - r) * cap;
    const std::uint64_t lo =
        std::max<std::uint64_t>(c_prev, rest >= n_total ? 0 : n_total - std::uint64_t(rest));
    const std::uint64_t hi = c_prev + cap;
    const std::uint64_t target = static_cast<std::uint64_t>(w_total * r / n_ranks);
    const std::size_t ja = std::lower_bound(cc.begin() + prev, cc.end(), lo) - cc.begin();
    const std::size_t jb = (std::upper_bound(cc.begin() + prev, cc.end(), hi) - cc.begin()) - 1;
    std::size_t j;
    if (ja <= jb) {
      // Boundary in [ja, jb] with cumulative weight closest to the target (ties: the lower).
      std::size_t jt = std::lower_bound(wc.begin() + ja, wc.begin() + jb + 1, target) - wc.begin();
      j = std::min(jt, jb);
      if (jt > ja) {
        const std::uint64_t below = target - wc[jt - 1];
        const std::uint64_t above = jt <= jb ? wc[jt] - target : ~std::uint64_t(0);
        if (below <= above) j = jt - 1;
      }
    } else {
      // No leaf boundary inside the count window (a leaf too big to cut): least violation.
      j = (lo - cc[jb] <= cc[ja] - hi) ? jb : ja;
      if (blocking) blocking->push_back(jb);  // leaf jb spans the whole window
    }
    cut[r] = std::max(j, prev);
  }
  return cut;
}

int Decomposition::owner(PeanoKey key) const {
  if (splits_.size() < 2) return 0;
  const auto it = std::upper_bound(splits_.begin(), splits_.end(), key);
  const int r = static_cast<int>(it - splits_.begin()) - 1;
  return std::min(std::max(r, 0), static_cast<int>(splits_.size()) - 2);
}

BalanceReport Decomposition::balance(const mpi::Communicator& comm,
                                     const particles::ParticleStore& store) const {
  double local_cost = 0.0;
  for (float c : store.cost) local_cost += c;
  // Gathered and summed in rank order, so every rank reports bitwise the same figures.
  const std::vector<std::uint64_t> counts = comm.allgather<std::uint64_t>(store.size());
  const std::vector<double> costs = comm.allgather(local_cost);
  BalanceReport rep;
  for (int r = 0; r < comm.size(); ++r) {
    rep.n_total += counts[r];
    rep.max_count = std::max(rep.max_count, counts[r]);
    rep.total_cost += costs[r];
    rep.max_cost = std::max(rep.max_cost, costs[r]);
  }
  rep.mean_count = double(rep.n_total) / comm.size();
  rep.count_imbalance = rep.n_total > 0 ? double(rep.max_count) / rep.mean_count : 1.0;
  rep.cost_imbalance =
      rep.total_cost > 0 ? rep.max_cost / (rep.total_cost / comm.size()) : rep.count_imbalance;
  rep.n_leaves = leaves_.size();
  return rep;
}

bool Decomposition::needs_rebalance(const mpi::Communicator& comm,
                                    const particles::ParticleStore& store, bool force) const {
  const bool forced = comm.any(force);
  const BalanceReport rep = balance(comm, store);
  return forced || splits_.size() != static_cast<std::size_t>(comm.size()) + 1 ||
         rep.cost_imbalance > 1.0 + params_.imbalance_tolerance;
}

}  // namespace gadfly::domain
