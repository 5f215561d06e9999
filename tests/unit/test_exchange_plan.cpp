// ExchangePlan: round trips on 1, 2 and 3 ranks; every item arrives exactly once, columns of
// different types stay aligned, kept items come back in this rank's block, subsets and prefixes.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "gadfly/base/types.hpp"
#include "gadfly/mpi/exchange_plan.hpp"

using gadfly::Vec3;
using gadfly::mpi::Communicator;
using gadfly::mpi::ExchangePlan;

namespace {

// Global item g lives on rank g % size at start; its id is g, its value 0.5 * g.
struct Items {
  std::vector<long long> id;
  std::vector<double> value;
  std::vector<Vec3> pos;
  std::vector<int> dest;
};

Items make_items(const Communicator& comm, long long n_global, unsigned seed) {
  Items it;
  std::mt19937 rng(seed);
  for (long long g = 0; g < n_global; ++g) {
    const int d = static_cast<int>(rng() % comm.size());
    if (g % comm.size() != comm.rank()) continue;
    it.id.push_back(g);
    it.value.push_back(0.5 * g);
    it.pos.push_back({double(g), -double(g), 1.0});
    it.dest.push_back(d);
  }
  return it;
}

}  // namespace

TEST(ExchangePlan, EveryItemArrivesOnceWithAlignedColumns) {
  Communicator comm;
  const long long n = 1000;
  Items it = make_items(comm, n, 11);
  ExchangePlan plan(comm, it.dest);
  std::vector<long long> id = plan.exchange(it.id);
  std::vector<double> value = plan.exchange(it.value);
  std::vector<Vec3> pos = plan.exchange(it.pos);
  std::vector<int> dest = plan.exchange(it.dest);
  ASSERT_EQ(id.size(), plan.n_recv());
  ASSERT_EQ(value.size(), id.size());
  for (std::size_t k = 0; k < id.size(); ++k) {
    EXPECT_EQ(dest[k], comm.rank());
    EXPECT_EQ(value[k], 0.5 * id[k]);
    EXPECT_EQ(pos[k][0], double(id[k]));
    EXPECT_EQ(pos[k][1], -double(id[k]));
  }
  // Received in source-rank order: item g comes from rank g % size, increasing inside a block.
  for (int s = 0; s < comm.size(); ++s)
    for (std::size_t c = 0; c < plan.recv_counts()[s]; ++c) {
      const std::size_t k = plan.recv_displs()[s] + c;
      EXPECT_EQ(id[k] % comm.size(), s);
      if (c > 0) {
        EXPECT_LT(id[k - 1], id[k]);
      }
    }
  // Every item exactly once over all ranks.
  std::vector<long long> all = comm.allgatherv(id);
  std::sort(all.begin(), all.end());
  ASSERT_EQ(static_cast<long long>(all.size()), n);
  for (long long g = 0; g < n; ++g) EXPECT_EQ(all[g], g);
  EXPECT_EQ(comm.sum(static_cast<long long>(plan.n_send())), n);
}

TEST(ExchangePlan, RoundTripBackToTheSources) {
  Communicator comm;
  Items it = make_items(comm, 777, 5);
  ExchangePlan there(comm, it.dest);
  std::vector<long long> id = there.exchange(it.id);
  // Send each item back to where it came from: rank id % size.
  std::vector<int> home(id.size());
  for (std::size_t k = 0; k < id.size(); ++k) home[k] = static_cast<int>(id[k] % comm.size());
  ExchangePlan back(comm, home);
  std::vector<long long> returned = back.exchange(id);
  std::sort(returned.begin(), returned.end());
  EXPECT_EQ(returned, it.id);
}

TEST(ExchangePlan, KeptItemsComeBackInOwnBlock) {
  Communicator comm;
  Items it = make_items(comm, 300, 3);
  std::vector<int> self(it.id.size(), comm.rank());
  ExchangePlan plan(comm, self);
  for (int r = 0; r < comm.size(); ++r)
    EXPECT_EQ(plan.recv_counts()[r], r == comm.rank() ? it.id.size() : 0u);
  EXPECT_EQ(plan.exchange(it.id), it.id);
}

TEST(ExchangePlan, SelectedItemsAndPrefix) {
  Communicator comm;
  Items it = make_items(comm, 500, 9);
  // Send only every third local item; the first half of the local items are the "prefix".
  std::vector<std::size_t> items;
  std::vector<int> dest;
  for (std::size_t k = 0; k < it.id.size(); k += 3) {
    items.push_back(k);
    dest.push_back(it.dest[k]);
  }
  const std::size_t n_prefix = it.id.size() / 2;
  ExchangePlan plan(comm, items, dest);
  std::vector<long long> id = plan.exchange(it.id);
  std::vector<std::size_t> prefix_counts;
  std::vector<long long> prefix(n_prefix);
  std::copy(it.id.begin(), it.id.begin() + n_prefix, prefix.begin());
  std::vector<long long> pid = plan.exchange_prefix(prefix, n_prefix, prefix_counts);
  EXPECT_EQ(comm.sum(static_cast<long long>(id.size())),
            comm.sum(static_cast<long long>(items.size())));
  // The prefix items of each source block are the first ones of the full block.
  std::size_t p = 0;
  for (int s = 0; s < comm.size(); ++s) {
    ASSERT_LE(prefix_counts[s], plan.recv_counts()[s]);
    for (std::size_t c = 0; c < prefix_counts[s]; ++c, ++p)
      EXPECT_EQ(pid[p], id[plan.recv_displs()[s] + c]);
  }
  EXPECT_EQ(p, pid.size());
  std::vector<long long> all = comm.allgatherv(id);
  std::sort(all.begin(), all.end());
  EXPECT_TRUE(std::adjacent_find(all.begin(), all.end()) == all.end());
  for (long long g : all) EXPECT_EQ((g / comm.size()) % 3, 0);
}

TEST(ExchangePlan, EmptyRanksTakePart) {
  Communicator comm;
  std::vector<double> column;
  std::vector<int> dest;
  if (comm.rank() == 0)
    for (int k = 0; k < 10; ++k) {
      column.push_back(k);
      dest.push_back(k % comm.size());
    }
  ExchangePlan plan(comm, dest);
  std::vector<double> got = plan.exchange(column);
  for (double v : got) EXPECT_EQ(static_cast<int>(v) % comm.size(), comm.rank());
  EXPECT_EQ(comm.sum(static_cast<int>(got.size())), 10);
}
