/// @file exchange_plan.hpp  Records bound for other ranks (DESIGN.md 6, pattern 2).
///
/// An ExchangePlan is built once from a destination rank per item (or per item of a selected
/// list) and then moves any number of columns (std::vector<T>, one entry per local item) with
/// the same routing. Items are sent grouped by destination rank and, inside a group, in
/// increasing item order; the receiver gets them in source-rank order. Items whose destination
/// is this rank come back in this rank's received block (no MPI traffic for them).
///
/// Memory: exchange() holds one send buffer and one receive buffer of the column's type at a
/// time, so a caller that moves a ParticleStore column by column never has more than one column
/// in flight. The all-to-all itself runs in rounds of Communicator::kDefaultChunkBytes per rank
/// pair.
#pragma once

#include <cstddef>
#include <optional>
#include <type_traits>
#include <vector>

#include "gadfly/mpi/communicator.hpp"

namespace gadfly::mpi {

/// Routing of local items to destination ranks; reusable for every column of the items.
class ExchangePlan {
 public:
  /// Empty plan (sends and receives nothing); assign a built plan before use.
  ExchangePlan() = default;
  /// Plan for every local item: item i goes to rank dest[i] (collective).
  ExchangePlan(const Communicator& comm, const std::vector<int>& dest);
  /// Plan for selected items: item items[k] (an index into the columns) goes to rank dest[k]
  /// (collective). Items not listed are not sent.
  ExchangePlan(const Communicator& comm, const std::vector<std::size_t>& items,
               const std::vector<int>& dest);

  /// Send the planned items of column to their destinations; returns the received items in
  /// source-rank order (collective). column must be indexable by every planned item index.
  template <class T>
  std::vector<T> exchange(const std::vector<T>& column) const {
    static_assert(std::is_trivially_copyable_v<T>, "exchange needs trivially copyable items");
    std::vector<T> send(send_order_.size());
    for (std::size_t k = 0; k < send_order_.size(); ++k) send[k] = column[send_order_[k]];
    if (!comm_) return {};
    std::vector<std::size_t> recv_counts;
    return comm_->alltoallv(send, send_counts_, recv_counts);
  }

  /// Like exchange() but only for the planned items whose index is below n_prefix (e.g. the gas
  /// particles, stored first, for a gas-only column of n_prefix entries). Collective; fills
  /// recv_counts with the number of items received from each rank.
  template <class T>
  std::vector<T> exchange_prefix(const std::vector<T>& column, std::size_t n_prefix,
                                 std::vector<std::size_t>& recv_counts) const {
    static_assert(std::is_trivially_copyable_v<T>, "exchange needs trivially copyable items");
    std::vector<T> send;
    std::vector<std::size_t> counts(send_counts_.size(), 0);
    std::size_t k = 0;
    for (std::size_t r = 0; r < send_counts_.size(); ++r)
      for (std::size_t c = 0; c < send_counts_[r]; ++c, ++k)
        if (send_order_[k] < n_prefix) {
          send.push_back(column[send_order_[k]]);
          ++counts[r];
        }
    if (!comm_) return {};
    return comm_->alltoallv(send, counts, recv_counts);
  }

  /// Number of items sent to each rank.
  const std::vector<std::size_t>& send_counts() const { return send_counts_; }
  /// Offset of each destination rank's block in the send order.
  const std::vector<std::size_t>& send_displs() const { return send_displs_; }
  /// Item indices in the order they are sent (grouped by destination rank).
  const std::vector<std::size_t>& send_order() const { return send_order_; }
  /// Number of items received from each rank.
  const std::vector<std::size_t>& recv_counts() const { return recv_counts_; }
  /// Offset of each source rank's block in the received column.
  const std::vector<std::size_t>& recv_displs() const { return recv_displs_; }
  /// Total number of items this rank sends (including those kept on this rank).
  std::size_t n_send() const { return send_order_.size(); }
  /// Total number of items this rank receives (including those it kept).
  std::size_t n_recv() const { return n_recv_; }

 private:
  void build(const Communicator& comm, const std::vector<std::size_t>* items,
             const std::vector<int>& dest);

  std::optional<Communicator> comm_;  // a copy (two ints); empty for a default plan
  std::vector<std::size_t> send_counts_, send_displs_, send_order_;
  std::vector<std::size_t> recv_counts_, recv_displs_;
  std::size_t n_recv_ = 0;
};

}  // namespace gadfly::mpi
