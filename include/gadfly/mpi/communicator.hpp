/// @file communicator.hpp  The communicator wrapper: every MPI call of gadfly goes through here.
///
/// Typed operations are templates over trivially copyable types that forward to a few byte-level
/// primitives implemented in src/mpi/communicator.cpp, so <mpi.h> is included only in src/mpi/.
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace gadfly::mpi {

/// Initialises MPI on construction and finalises it on destruction (one per process, in main).
class Environment {
 public:
  /// Calls MPI_Init (if not yet initialised).
  Environment(int* argc, char*** argv);
  ~Environment();
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;
};

/// Reduction operations.
enum class Op { Sum, Min, Max };

/// Wraps an MPI communicator (MPI_COMM_WORLD by default).
class Communicator {
 public:
  /// The world communicator.
  Communicator();
  /// This rank's index.
  int rank() const { return rank_; }
  /// Number of ranks.
  int size() const { return size_; }
  /// True on rank 0.
  bool is_root() const { return rank_ == 0; }

  /// Block until all ranks arrive.
  void barrier() const;

  /// Element-wise in-place reduction over all ranks (double, float, int, int64, uint64).
  template <class T>
  void allreduce(T* data, int count, Op op) const {
    allreduce_impl(data, count, kind_of<T>(), op);
  }
  /// Reduction of a single value.
  template <class T>
  T allreduce(T value, Op op) const {
    allreduce(&value, 1, op);
    return value;
  }
  template <class T>
  T sum(T value) const { return allreduce(value, Op::Sum); }
  template <class T>
  T min(T value) const { return allreduce(value, Op::Min); }
  template <class T>
  T max(T value) const { return allreduce(value, Op::Max); }
  /// True on all ranks if it is true on any rank.
  bool any(bool flag) const { return max<int>(flag ? 1 : 0) != 0; }

  /// Deterministic sum: gathers every rank's value and adds them in rank order, so the result is
  /// bitwise the same on every rank and independent of the reduction tree.
  double ordered_sum(double value) const;

  /// Gather one value from every rank onto every rank.
  template <class T>
  std::vector<T> allgather(const T& value) const {
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<T> out(size_);
    allgather_bytes(&value, sizeof(T), out.data());
    return out;
  }

  /// Concatenate every rank's vector in rank order onto every rank.
  template <class T>
  std::vector<T> allgatherv(const std::vector<T>& local) const {
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<long long> counts = allgather<long long>(static_cast<long long>(local.size()));
    long long total = 0;
    for (long long c : counts) total += c;
    std::vector<T> out(static_cast<std::size_t>(total));
    allgatherv_bytes(local.data(), local.size() * sizeof(T), out.data(), counts, sizeof(T));
    return out;
  }

  /// Broadcast a trivially copyable value from root.
  template <class T>
  void broadcast(T& value, int root = 0) const {
    static_assert(std::is_trivially_copyable_v<T>);
    broadcast_bytes(&value, sizeof(T), root);
  }
  /// Broadcast a string from root.
  void broadcast(std::string& value, int root = 0) const;

  /// All-to-all of variable-size blocks. send holds the blocks for rank 0, 1, ... in order,
  /// send_counts[r] elements each; returns the received elements in rank order and fills
  /// recv_counts. Exchanges counts first; sends in chunks of at most max_bytes_per_round bytes
  /// per rank pair so that a memory budget is respected.
  template <class T>
  std::vector<T> alltoallv(const std::vector<T>& send, const std::vector<std::size_t>& send_counts,
                           std::vector<std::size_t>& recv_counts) const {
    static_assert(std::is_trivially_copyable_v<T>);
    recv_counts = alltoall_counts(send_counts);
    std::size_t total = 0;
    for (std::size_t c : recv_counts) total += c;
    std::vector<T> recv(total);
    alltoallv_bytes(send.data(), send_counts, recv.data(), recv_counts, sizeof(T));
    return recv;
  }

  /// Exchange one count per rank pair: out[r] is what rank r sent to this rank.
  std::vector<std::size_t> alltoall_counts(const std::vector<std::size_t>& send_counts) const;

  /// Collective error agreement: every rank passes its local error (or nothing); all ranks
  /// return the message of the lowest rank that had one, or nothing if no rank failed.
  std::optional<std::string> agree_on_error(const std::optional<std::string>& local_error) const;

  /// Abort every rank with the given exit code.
  [[noreturn]] void abort(int code) const;

  /// Budget for one round of alltoallv, bytes per rank pair (ExchangePlan uses it).
  static constexpr std::size_t kDefaultChunkBytes = std::size_t(64) << 20;

 private:
  enum class Kind { Double, Float, Int, Int64, UInt64, Char };
  template <class T>
  static constexpr Kind kind_of() {
    if constexpr (std::is_same_v<T, double>) return Kind::Double;
    else if constexpr (std::is_same_v<T, float>) return Kind::Float;
    else if constexpr (std::is_same_v<T, int>) return Kind::Int;
    else if constexpr (std::is_same_v<T, long long> || std::is_same_v<T, long>) return Kind::Int64;
    else if constexpr (std::is_same_v<T, unsigned long long> || std::is_same_v<T, unsigned long>)
      return Kind::UInt64;
    else if constexpr (std::is_same_v<T, char> || std::is_same_v<T, signed char>) return Kind::Char;
    else static_assert(sizeof(T) == 0, "unsupported reduction type");
  }
  void allreduce_impl(void* data, int count, Kind kind, Op op) const;
  void allgather_bytes(const void* send, std::size_t bytes, void* recv) const;
  void allgatherv_bytes(const void* send, std::size_t bytes, void* recv,
                        const std::vector<long long>& counts, std::size_t elem_size) const;
  void broadcast_bytes(void* data, std::size_t bytes, int root) const;
  void alltoallv_bytes(const void* send, const std::vector<std::size_t>& send_counts, void* recv,
                       const std::vector<std::size_t>& recv_counts, std::size_t elem_size) const;

  int rank_ = 0;
  int size_ = 1;
};

}  // namespace gadfly::mpi
