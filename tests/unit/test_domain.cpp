// Domain decomposition on 1, 2 and 3 ranks: particles and all their columns preserved, keys
// inside contiguous ordered ranges, gas first, balance within the tolerance, a global order that
// does not depend on the number of ranks, and exchange_after_drift moving exactly the particles
// whose key left their rank's range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "gadfly/domain/decomposition.hpp"

using gadfly::Box;
using gadfly::ParticleId;
using gadfly::Vec3;
using gadfly::domain::BalanceReport;
using gadfly::domain::Decomposition;
using gadfly::domain::DomainParams;
using gadfly::domain::KeyGrid;
using gadfly::domain::PeanoKey;
using gadfly::domain::TopLeaf;
using gadfly::mpi::Communicator;
using gadfly::particles::ParticleStore;

namespace {

struct Global {
  Vec3 pos, vel;
  double mass;
  bool gas;
  float cost;
};

enum class Layout { Uniform, Clustered };
enum class Start { RoundRobin, AllOnRankZero };

Box tube() {
  return Box::periodic_box({2.0, 0.25, 0.25}, 3);
}

// The same global set on every rank; ID = index.
std::vector<Global> make_globals(const Box& box, Layout layout, bool with_cost, int n,
                                 unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const Vec3 span = box.any_periodic() ? box.len : Vec3{1.0, 0.7, 0.4};
  std::vector<Global> all(n);
  for (int i = 0; i < n; ++i) {
    Vec3 x;
    if (layout == Layout::Clustered && i % 4 != 0) {
      const double cx = (i % 3) * 0.3 * span[0] + 0.1;
      for (int d = 0; d < 3; ++d) x[d] = (d == 0 ? cx : 0.5 * span[d]) + 0.02 * g(rng);
    } else {
      for (int d = 0; d < 3; ++d) x[d] = u(rng) * span[d];
    }
    for (int d = 0; d < 3; ++d)
      if (box.periodic[d]) x[d] -= box.len[d] * std::floor(x[d] / box.len[d]);
    Vec3 v{g(rng), g(rng), g(rng)};
    // Costs rise towards low x so a cost-balanced split differs from a count-balanced one.
    const float cost = with_cost ? static_cast<float>(1.0 + 3.0 * (x[0] < 0.5 * span[0])) : 0.0f;
    all[i] = {x, v, 1.0 + 0.001 * i, i % 3 == 0, cost};
  }
  return all;
}

// This rank's initial share, gas first (in ID order), as a reader would hand it over.
ParticleStore make_store(const Communicator& comm, const std::vector<Global>& all, Start start) {
  std::vector<std::size_t> gas, other;
  for (std::size_t g = 0; g < all.size(); ++g) {
    const int r = start == Start::AllOnRankZero ? 0 : static_cast<int>((g * 7) % comm.size());
    if (r != comm.rank()) continue;
    (all[g].gas ? gas : other).push_back(g);
  }
  ParticleStore s;
  s.resize(gas.size() + other.size(), gas.size());
  std::size_t k = 0;
  for (auto* list : {&gas, &other})
    for (std::size_t g : *list) {
      s.pos[k] = all[g].pos;
      s.vel[k] = all[g].vel;
      s.mass[k] = all[g].mass;
      s.id[k] = g;
      s.type[k] = all[g].gas ? 0 : 1;
      s.cost[k] = all[g].cost;
      if (all[g].gas) {
        s.u[k] = 10.0 + g;
        s.hsml[k] = 0.01 * g;
        s.curl_v[k] = {double(g), 0.0, -double(g)};
      }
      ++k;
    }
  return s;
}

// Checks shared by every decomposition: conservation, alignment, ranges, local order.
void check_invariants(const Communicator& comm, const std::vector<Global>& all,
                      const ParticleStore& s, const Decomposition& dec) {
  // Counts, sum and xor of IDs, the sorted ID list.
  EXPECT_EQ(comm.sum(static_cast<unsigned long long>(s.size())), all.size());
  unsigned long long id_sum = 0, id_xor = 0;
  for (ParticleId id : s.id) {
    id_sum += id;
    id_xor ^= id;
  }
  std::vector<unsigned long long> xors = comm.allgather(id_xor);
  unsigned long long xor_all = 0, xor_ref = 0, sum_ref = 0;
  for (auto x : xors) xor_all ^= x;
  for (std::size_t g = 0; g < all.size(); ++g) {
    xor_ref ^= g;
    sum_ref += g;
  }
  EXPECT_EQ(comm.sum(id_sum), sum_ref);
  EXPECT_EQ(xor_all, xor_ref);
  std::vector<ParticleId> ids = comm.allgatherv(s.id);
  std::sort(ids.begin(), ids.end());
  ASSERT_EQ(ids.size(), all.size());
  for (std::size_t g = 0; g < ids.size(); ++g) ASSERT_EQ(ids[g], g);

  // Columns aligned with the IDs; gas first with the gas columns along.
  ASSERT_EQ(s.vel.size(), s.size());
  ASSERT_EQ(s.hsml.size(), s.n_gas());
  for (std::size_t k = 0; k < s.size(); ++k) {
    const Global& g = all[s.id[k]];
    EXPECT_EQ(s.pos[k], g.pos);
    EXPECT_EQ(s.vel[k], g.vel);
    EXPECT_EQ(s.mass[k], g.mass);
    EXPECT_EQ(s.cost[k], g.cost);
    EXPECT_EQ(s.type[k] == 0, k < s.n_gas()) << "gas first";
    if (k < s.n_gas()) {
      EXPECT_EQ(s.u[k], 10.0 + s.id[k]);
      EXPECT_EQ(s.hsml[k], 0.01 * s.id[k]);
      EXPECT_EQ(s.curl_v[k][2], -double(s.id[k]));
    }
  }
  // Ranges contiguous, ordered by rank, covering the key space; keys inside this rank's range
  // and equal to the grid's key of the position; local order (key, ID) within gas and the rest.
  const auto& sp = dec.splits();
  ASSERT_EQ(sp.size(), static_cast<std::size_t>(comm.size()) + 1);
  EXPECT_EQ(sp.front(), 0u);
  EXPECT_EQ(sp.back(), gadfly::domain::kKeyEnd);
  EXPECT_TRUE(std::is_sorted(sp.begin(), sp.end()));
  EXPECT_EQ(comm.allgather(sp.back()), std::vector<PeanoKey>(comm.size(), sp.back()));
  for (std::size_t r = 1; r < sp.size(); ++r)
    EXPECT_EQ(comm.allgather(sp[r]), std::vector<PeanoKey>(comm.size(), sp[r]));
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_EQ(s.key[k], dec.grid().key(s.pos[k]));
    EXPECT_GE(s.key[k], sp[comm.rank()]);
    EXPECT_LT(s.key[k], sp[comm.rank() + 1]);
    if (k > 0 && k != s.n_gas()) {
      EXPECT_TRUE(s.key[k - 1] < s.key[k] || (s.key[k - 1] == s.key[k] && s.id[k - 1] < s.id[k]));
    }
  }
}

// The global sequences expected on any number of ranks: gas by (key, ID), then the rest.
void reference_order(const Box& box, const std::vector<Global>& all, const DomainParams& p,
                     std::vector<ParticleId>& gas, std::vector<ParticleId>& other) {
  const double inf = std::numeric_limits<double>::infinity();
  Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
  for (const Global& g : all)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], g.pos[d]);
      hi[d] = std::max(hi[d], g.pos[d]);
    }
  const KeyGrid grid = KeyGrid::make(box, lo, hi, p.open_box_pad);
  std::vector<PeanoKey> key(all.size());
  gas.clear();
  other.clear();
  for (std::size_t g = 0; g < all.size(); ++g) {
    key[g] = grid.key(all[g].pos);
    (all[g].gas ? gas : other).push_back(g);
  }
  auto by_key = [&](ParticleId a, ParticleId b) {
    return key[a] != key[b] ? key[a] < key[b] : a < b;
  };
  std::sort(gas.begin(), gas.end(), by_key);
  std::sort(other.begin(), other.end(), by_key);
}

void check_global_order(const Communicator& comm, const Box& box, const std::vector<Global>& all,
                        const ParticleStore& s, const DomainParams& p) {
  std::vector<ParticleId> gas_ref, other_ref;
  reference_order(box, all, p, gas_ref, other_ref);
  std::vector<ParticleId> gas(s.id.begin(), s.id.begin() + s.n_gas());
  std::vector<ParticleId> other(s.id.begin() + s.n_gas(), s.id.end());
  EXPECT_EQ(comm.allgatherv(gas), gas_ref);
  EXPECT_EQ(comm.allgatherv(other), other_ref);
}

struct Case {
  bool periodic;
  Layout layout;
  bool with_cost;
  Start start;
  double slack = 0.1;
};

void run_decomposition(const Case& c) {
  Communicator comm;
  const Box box = c.periodic ? tube() : Box{};
  const std::vector<Global> all = make_globals(box, c.layout, c.with_cost, 3000, 42);
  ParticleStore s = make_store(comm, all, c.start);
  DomainParams p;
  p.slack = c.slack;
  Decomposition dec(p);
  const BalanceReport rep = dec.decompose(comm, box, s);
  check_invariants(comm, all, s, dec);
  check_global_order(comm, box, all, s, p);
  EXPECT_EQ(rep.n_total, all.size());
  if (comm.is_root() && std::getenv("GADFLY_TEST_VERBOSE"))
    std::printf("ranks %d: count max/mean %.4f  cost max/mean %.4f  leaves %zu  moved %llu\n",
                comm.size(), rep.count_imbalance, rep.cost_imbalance, rep.n_leaves,
                static_cast<unsigned long long>(rep.n_moved));
  // The memory ceiling holds exactly (no duplicate keys here, so every leaf can be cut).
  const std::uint64_t n_ranks = comm.size();
  const std::uint64_t cap =
      std::max<std::uint64_t>((all.size() + n_ranks - 1) / n_ranks,
                              static_cast<std::uint64_t>((1.0 + p.slack) * all.size() / n_ranks));
  EXPECT_LE(rep.max_count, cap);
  if (c.layout == Layout::Uniform) {
    EXPECT_LE(rep.cost_imbalance, 1.0 + p.imbalance_tolerance)
        << "count " << rep.count_imbalance << " leaves " << rep.n_leaves;
    EXPECT_FALSE(dec.needs_rebalance(comm, s));
  }
  EXPECT_TRUE(dec.needs_rebalance(comm, s, comm.rank() == comm.size() - 1));
  // Decomposing again moves nothing and finds the same split points.
  const std::vector<PeanoKey> splits = dec.splits();
  const BalanceReport again = dec.decompose(comm, box, s);
  EXPECT_EQ(again.n_moved, 0u);
  EXPECT_EQ(dec.splits(), splits);
}

}  // namespace

TEST(Domain, UniformTubeCounts) {
  run_decomposition({true, Layout::Uniform, false, Start::RoundRobin});
}
TEST(Domain, UniformTubeCosts) {
  // Costs 4x higher in half the tube: balancing them needs up to ~1.4x the mean count per rank,
  // so the ceiling is relaxed here; CeilingBindsBeforeCost keeps a tight one.
  run_decomposition({true, Layout::Uniform, true, Start::RoundRobin, 1.0});
}
TEST(Domain, CeilingBindsBeforeCost) {
  run_decomposition({true, Layout::Clustered, true, Start::RoundRobin, 0.05});
}
TEST(Domain, ClusteredTubeFromRankZero) {
  run_decomposition({true, Layout::Clustered, true, Start::AllOnRankZero});
}
TEST(Domain, UniformOpenBox) {
  run_decomposition({false, Layout::Uniform, false, Start::AllOnRankZero});
}
TEST(Domain, ClusteredOpenBox) {
  run_decomposition({false, Layout::Clustered, false, Start::RoundRobin});
}

TEST(Domain, SplitsDoNotDependOnTheStartingDistribution) {
  Communicator comm;
  const Box box = tube();
  const std::vector<Global> all = make_globals(box, Layout::Clustered, true, 2000, 3);
  ParticleStore a = make_store(comm, all, Start::RoundRobin);
  ParticleStore b = make_store(comm, all, Start::AllOnRankZero);
  Decomposition da, db;
  da.decompose(comm, box, a);
  db.decompose(comm, box, b);
  EXPECT_EQ(da.splits(), db.splits());
  EXPECT_EQ(a.id, b.id);
}

TEST(Domain, TopNodeFactorSetsTheLeavesPerRank) {
  // TopNodeFactor f (leaf_fraction = 1/f): no top-level leaf holds more than 1/f of one rank's
  // share, so there are at least f leaves per rank, and a larger f gives more leaves.
  Communicator comm;
  const Box box = tube();
  const std::vector<Global> all = make_globals(box, Layout::Uniform, false, 3000, 11);
  std::size_t previous = 0;
  for (double factor : {2.0, 8.0, 32.0}) {
    ParticleStore s = make_store(comm, all, Start::RoundRobin);
    DomainParams p;
    p.leaf_fraction = 1.0 / factor;
    Decomposition dec(p);
    const BalanceReport rep = dec.decompose(comm, box, s);
    check_invariants(comm, all, s, dec);
    EXPECT_GE(static_cast<double>(rep.n_leaves), factor * comm.size()) << "factor " << factor;
    const std::uint64_t per_leaf_max = all.size() / (factor * comm.size());
    for (const auto& leaf : dec.leaves())
      EXPECT_TRUE(leaf.count <= std::max<std::uint64_t>(1, per_leaf_max) || leaf.size == 1);
    EXPECT_GT(rep.n_leaves, previous) << "factor " << factor;
    previous = rep.n_leaves;
  }
}

TEST(Domain, CostImbalanceTriggersRebalance) {
  Communicator comm;
  const Box box = tube();
  const std::vector<Global> all = make_globals(box, Layout::Uniform, false, 1500, 8);
  ParticleStore s = make_store(comm, all, Start::RoundRobin);
  DomainParams p;
  p.slack = 2.0;  // cost balance below needs up to ~1.7x the mean count on a cheap rank
  Decomposition dec(p);
  dec.decompose(comm, box, s);
  EXPECT_FALSE(dec.needs_rebalance(comm, s));
  // The last rank's particles become expensive: only a multi-rank run is out of balance.
  for (float& c : s.cost) c = comm.rank() == comm.size() - 1 ? 5.0f : 1.0f;
  EXPECT_EQ(dec.needs_rebalance(comm, s), comm.size() > 1);
  const BalanceReport rep = dec.decompose(comm, box, s);
  EXPECT_LE(rep.cost_imbalance, 1.0 + dec.params().imbalance_tolerance);
  EXPECT_FALSE(dec.needs_rebalance(comm, s));
}

TEST(Domain, ExchangeAfterDriftMovesOnlyParticlesThatLeftTheirRange) {
  Communicator comm;
  for (bool periodic : {true, false}) {
    const Box box = periodic ? tube() : Box{};
    const std::vector<Global> all = make_globals(box, Layout::Uniform, false, 2400, 17);
    ParticleStore s = make_store(comm, all, Start::RoundRobin);
    Decomposition dec;
    dec.decompose(comm, box, s);
    const std::vector<PeanoKey> splits = dec.splits();
    // Drift; periodic positions are wrapped back into the box, as the integrator does.
    const double dt = 0.02;
    for (std::size_t k = 0; k < s.size(); ++k)
      for (int d = 0; d < 3; ++d) {
        s.pos[k][d] += dt * s.vel[k][d];
        if (box.periodic[d]) s.pos[k][d] -= box.len[d] * std::floor(s.pos[k][d] / box.len[d]);
      }
    std::vector<ParticleId> stayers, movers;
    std::vector<int> mover_dest;
    for (std::size_t k = 0; k < s.size(); ++k) {
      const int r = dec.owner(dec.grid().key(s.pos[k]));
      if (r == comm.rank()) {
        stayers.push_back(s.id[k]);
      } else {
        movers.push_back(s.id[k]);
        mover_dest.push_back(r);
      }
    }
    std::vector<ParticleId> moved_ids = comm.allgatherv(movers);
    std::vector<int> moved_dest = comm.allgatherv(mover_dest);
    std::vector<Vec3> drifted_pos(all.size());
    for (std::size_t k = 0; k < s.size(); ++k) drifted_pos[s.id[k]] = s.pos[k];
    comm.allreduce(&drifted_pos[0][0], static_cast<int>(3 * all.size()), gadfly::mpi::Op::Sum);

    const BalanceReport rep = dec.exchange_after_drift(comm, s);
    EXPECT_EQ(rep.n_moved, moved_ids.size());
    if (comm.size() > 1) {
      EXPECT_GT(moved_ids.size(), 0u) << "the drift should move someone";
    }
    EXPECT_EQ(dec.splits(), splits);
    // Here now: the stayers plus the movers sent to this rank, nothing else.
    std::vector<ParticleId> expect = stayers;
    for (std::size_t m = 0; m < moved_ids.size(); ++m)
      if (moved_dest[m] == comm.rank()) expect.push_back(moved_ids[m]);
    std::sort(expect.begin(), expect.end());
    std::vector<ParticleId> have = s.id;
    std::sort(have.begin(), have.end());
    EXPECT_EQ(have, expect);
    // Every column still aligned, keys in range, gas first, local order by (key, ID).
    std::vector<Global> drifted = all;
    for (std::size_t g = 0; g < all.size(); ++g) drifted[g].pos = drifted_pos[g];
    check_invariants(comm, drifted, s, dec);
  }
}

TEST(Domain, CutLeavesRespectsTheMemoryCeiling) {
  // All the weight sits in the first leaves: a pure cost cut would give rank 0 almost nothing
  // and the last rank almost everything; the ceiling bounds every piece.
  std::vector<TopLeaf> leaves;
  for (int j = 0; j < 400; ++j)
    leaves.push_back(TopLeaf{PeanoKey(j) * 16, 16, 1, j < 40 ? 1000u : 1u});
  for (int n_ranks : {1, 2, 3, 7}) {
    const std::uint64_t cap = static_cast<std::uint64_t>(1.1 * 400 / n_ranks) + 1;
    auto cut = gadfly::domain::cut_leaves(leaves, n_ranks, cap);
    ASSERT_EQ(cut.size(), static_cast<std::size_t>(n_ranks) + 1);
    EXPECT_EQ(cut.front(), 0u);
    EXPECT_EQ(cut.back(), leaves.size());
    for (int r = 0; r < n_ranks; ++r) {
      EXPECT_LE(cut[r], cut[r + 1]);
      EXPECT_LE(cut[r + 1] - cut[r], cap) << "rank " << r << " of " << n_ranks;
    }
  }
}

// local_order: (key, ID) order, gas first, for nearly sorted input (the insertion sort after a
// drift) and for shuffled input with repeated keys (beyond the insertion sort's budget), against
// std::sort of the same pairs: the order is total, so both must agree exactly.
TEST(Domain, LocalOrderIsTheKeyIdOrder) {
  std::mt19937_64 rng(7);
  for (const bool shuffled : {false, true}) {
    const std::size_t n = 5000, n_gas = 3000;
    std::vector<PeanoKey> key(n);
    std::vector<ParticleId> id(n);
    for (std::size_t i = 0; i < n; ++i) {
      key[i] = shuffled ? rng() % 600 : 1000 * i + rng() % 3000;  // repeats / a few swaps
      id[i] = (n - i) * 7 + 1;
    }
    const std::vector<std::size_t> order = gadfly::domain::local_order(key, id, n_gas);
    auto less = [&](std::size_t a, std::size_t b) {
      return key[a] != key[b] ? key[a] < key[b] : id[a] < id[b];
    };
    std::vector<std::size_t> ref(n);
    for (std::size_t i = 0; i < n; ++i) ref[i] = i;
    std::sort(ref.begin(), ref.begin() + n_gas, less);
    std::sort(ref.begin() + n_gas, ref.end(), less);
    EXPECT_EQ(order, ref) << (shuffled ? "shuffled" : "nearly sorted");
  }
}
