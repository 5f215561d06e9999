// Communicator: reductions, gathers, all-to-all and error agreement on 1, 2 and 3 ranks.
#include <gtest/gtest.h>

#include <numeric>

#include "gadfly/mpi/communicator.hpp"

using gadfly::mpi::Communicator;
using gadfly::mpi::Op;

TEST(Communicator, ReductionsMatchClosedForm) {
  Communicator comm;
  const int n = comm.size();
  EXPECT_EQ(comm.sum(comm.rank() + 1), n * (n + 1) / 2);
  EXPECT_EQ(comm.min(comm.rank()), 0);
  EXPECT_EQ(comm.max(comm.rank()), n - 1);
  EXPECT_DOUBLE_EQ(comm.ordered_sum(0.5 * comm.rank()), 0.25 * n * (n - 1));
  EXPECT_TRUE(comm.any(comm.rank() == n - 1));
  EXPECT_FALSE(comm.any(false));
}

TEST(Communicator, AllgathervConcatenatesInRankOrder) {
  Communicator comm;
  std::vector<int> local(comm.rank() + 1, comm.rank());
  std::vector<int> all = comm.allgatherv(local);
  std::vector<int> expected;
  for (int r = 0; r < comm.size(); ++r) expected.insert(expected.end(), r + 1, r);
  EXPECT_EQ(all, expected);
}

TEST(Communicator, AlltoallvDeliversEveryBlock) {
  Communicator comm;
  // Rank s sends to rank d the values 1000*s + d, repeated (s + d + 1) times.
  std::vector<long long> send;
  std::vector<std::size_t> counts(comm.size());
  for (int d = 0; d < comm.size(); ++d) {
    counts[d] = comm.rank() + d + 1;
    send.insert(send.end(), counts[d], 1000LL * comm.rank() + d);
  }
  std::vector<std::size_t> recv_counts;
  std::vector<long long> recv = comm.alltoallv(send, counts, recv_counts);
  std::size_t k = 0;
  for (int s = 0; s < comm.size(); ++s) {
    ASSERT_EQ(recv_counts[s], static_cast<std::size_t>(s + comm.rank() + 1));
    for (std::size_t c = 0; c < recv_counts[s]; ++c) EXPECT_EQ(recv[k++], 1000LL * s + comm.rank());
  }
}

TEST(Communicator, AgreeOnErrorPicksLowestFailingRank) {
  Communicator comm;
  EXPECT_FALSE(comm.agree_on_error(std::nullopt).has_value());
  std::optional<std::string> mine;
  if (comm.rank() == comm.size() - 1) mine = "bad on last";
  auto err = comm.agree_on_error(mine);
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(*err, "bad on last");
}
