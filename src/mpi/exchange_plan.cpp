#include "gadfly/mpi/exchange_plan.hpp"

#include <string>

#include "gadfly/base/error.hpp"

namespace gadfly::mpi {

ExchangePlan::ExchangePlan(const Communicator& comm, const std::vector<int>& dest) {
  build(comm, nullptr, dest);
}

ExchangePlan::ExchangePlan(const Communicator& comm, const std::vector<std::size_t>& items,
                           const std::vector<int>& dest) {
  if (items.size() != dest.size()) GADFLY_FATAL("ExchangePlan: items and dest differ in length");
  build(comm, &items, dest);
}

void ExchangePlan::build(const Communicator& comm, const std::vector<std::size_t>* items,
                         const std::vector<int>& dest) {
  comm_ = comm;
  const int n_ranks = comm.size();
  send_counts_.assign(n_ranks, 0);
  for (int d : dest) {
    if (d < 0 || d >= n_ranks)
      GADFLY_FATAL("ExchangePlan: destination rank " + std::to_string(d) + " out of range");
    ++send_counts_[d];
  }
  send_displs_.assign(n_ranks, 0);
  for (int r = 1; r < n_ranks; ++r) send_displs_[r] = send_displs_[r - 1] + send_counts_[r - 1];
  // Counting sort by destination; a stable pass keeps increasing item order inside each block,
  // which is what lets gas (stored first) arrive first within every source block.
  send_order_.resize(dest.size());
  std::vector<std::size_t> fill = send_displs_;
  for (std::size_t k = 0; k < dest.size(); ++k)
    send_order_[fill[dest[k]]++] = items ? (*items)[k] : k;
  recv_counts_ = comm.alltoall_counts(send_counts_);
  recv_displs_.assign(n_ranks, 0);
  for (int r = 1; r < n_ranks; ++r) recv_displs_[r] = recv_displs_[r - 1] + recv_counts_[r - 1];
  n_recv_ = n_ranks > 0 ? recv_displs_[n_ranks - 1] + recv_counts_[n_ranks - 1] : 0;
}

}  // namespace gadfly::mpi
