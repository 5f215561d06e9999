#include "gadfly/mpi/communicator.hpp"

#include <mpi.h>

#include <algorithm>
#include <cstdlib>

#include "gadfly/base/error.hpp"

namespace gadfly::mpi {

Environment::Environment(int* argc, char*** argv) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  // Threads within a rank (base/threads.hpp) never call MPI: the main thread makes every call.
  int provided = 0;
  if (!initialised) MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
}

Environment::~Environment() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

Communicator::Communicator() {
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

void Communicator::barrier() const {
  MPI_Barrier(MPI_COMM_WORLD);
}

void Communicator::allreduce_impl(void* data, int count, Kind kind, Op op) const {
  MPI_Datatype type = MPI_DOUBLE;
  switch (kind) {
    case Kind::Double:
      type = MPI_DOUBLE;
      break;
    case Kind::Float:
      type = MPI_FLOAT;
      break;
    case Kind::Int:
      type = MPI_INT;
      break;
    case Kind::Int64:
      type = MPI_LONG_LONG;
      break;
    case Kind::UInt64:
      type = MPI_UNSIGNED_LONG_LONG;
      break;
    case Kind::Char:
      type = MPI_SIGNED_CHAR;
      break;
  }
  MPI_Op mop = op == Op::Sum ? MPI_SUM : (op == Op::Min ? MPI_MIN : MPI_MAX);
  MPI_Allreduce(MPI_IN_PLACE, data, count, type, mop, MPI_COMM_WORLD);
}

double Communicator::ordered_sum(double value) const {
  std::vector<double> all = allgather(value);
  double total = 0.0;
  for (double v : all) total += v;
  return total;
}

void Communicator::allgather_bytes(const void* send, std::size_t bytes, void* recv) const {
  MPI_Allgather(send, static_cast<int>(bytes), MPI_BYTE, recv, static_cast<int>(bytes), MPI_BYTE,
                MPI_COMM_WORLD);
}

void Communicator::allgatherv_bytes(const void* send, std::size_t bytes, void* recv,
                                    const std::vector<long long>& counts,
                                    std::size_t elem_size) const {
  std::vector<int> rc(size_), displ(size_);
  long long offset = 0;
  for (int r = 0; r < size_; ++r) {
    long long b = counts[r] * static_cast<long long>(elem_size);
    if (b > 0x7fffffffLL || offset > 0x7fffffffLL)
      GADFLY_FATAL("allgatherv larger than 2 GiB; use alltoallv in chunks");
    rc[r] = static_cast<int>(b);
    displ[r] = static_cast<int>(offset);
    offset += b;
  }
  MPI_Allgatherv(send, static_cast<int>(bytes), MPI_BYTE, recv, rc.data(), displ.data(), MPI_BYTE,
                 MPI_COMM_WORLD);
}

void Communicator::broadcast_bytes(void* data, std::size_t bytes, int root) const {
  MPI_Bcast(data, static_cast<int>(bytes), MPI_BYTE, root, MPI_COMM_WORLD);
}

void Communicator::broadcast(std::string& value, int root) const {
  long long n = static_cast<long long>(value.size());
  broadcast(n, root);
  value.resize(static_cast<std::size_t>(n));
  if (n > 0) broadcast_bytes(value.data(), static_cast<std::size_t>(n), root);
}

std::vector<std::size_t> Communicator::alltoall_counts(
    const std::vector<std::size_t>& send_counts) const {
  std::vector<unsigned long long> s(send_counts.begin(), send_counts.end()), r(size_);
  MPI_Alltoall(s.data(), 1, MPI_UNSIGNED_LONG_LONG, r.data(), 1, MPI_UNSIGNED_LONG_LONG,
               MPI_COMM_WORLD);
  return std::vector<std::size_t>(r.begin(), r.end());
}

void Communicator::alltoallv_bytes(const void* send, const std::vector<std::size_t>& send_counts,
                                   void* recv, const std::vector<std::size_t>& recv_counts,
                                   std::size_t elem_size) const {
  // Rounds of at most kDefaultChunkBytes per rank pair keep the int counts of MPI valid and the
  // MPI buffers within a memory budget.
  const std::size_t chunk = kDefaultChunkBytes;
  std::vector<std::size_t> send_off(size_ + 1, 0), recv_off(size_ + 1, 0);
  std::size_t max_bytes = 0;
  for (int r = 0; r < size_; ++r) {
    send_off[r + 1] = send_off[r] + send_counts[r] * elem_size;
    recv_off[r + 1] = recv_off[r] + recv_counts[r] * elem_size;
    max_bytes = std::max({max_bytes, send_counts[r] * elem_size, recv_counts[r] * elem_size});
  }
  long long rounds = static_cast<long long>((max_bytes + chunk - 1) / chunk);
  rounds = max(rounds);
  const char* sbuf = static_cast<const char*>(send);
  char* rbuf = static_cast<char*>(recv);
  std::vector<int> sc(size_), sd(size_), rc(size_), rd(size_);
  std::vector<char> stage_send, stage_recv;
  for (long long round = 0; round < rounds; ++round) {
    std::size_t begin = static_cast<std::size_t>(round) * chunk;
    std::size_t stot = 0, rtot = 0;
    for (int r = 0; r < size_; ++r) {
      std::size_t sb = send_off[r + 1] - send_off[r];
      std::size_t rb = recv_off[r + 1] - recv_off[r];
      sc[r] = static_cast<int>(begin < sb ? std::min(chunk, sb - begin) : 0);
      rc[r] = static_cast<int>(begin < rb ? std::min(chunk, rb - begin) : 0);
      sd[r] = static_cast<int>(stot);
      rd[r] = static_cast<int>(rtot);
      stot += sc[r];
      rtot += rc[r];
    }
    stage_send.resize(std::max<std::size_t>(stot, 1));
    stage_recv.resize(std::max<std::size_t>(rtot, 1));
    for (int r = 0; r < size_; ++r)
      if (sc[r] > 0) std::memcpy(stage_send.data() + sd[r], sbuf + send_off[r] + begin, sc[r]);
    MPI_Alltoallv(stage_send.data(), sc.data(), sd.data(), MPI_BYTE, stage_recv.data(), rc.data(),
                  rd.data(), MPI_BYTE, MPI_COMM_WORLD);
    for (int r = 0; r < size_; ++r)
      if (rc[r] > 0) std::memcpy(rbuf + recv_off[r] + begin, stage_recv.data() + rd[r], rc[r]);
  }
}

std::optional<std::string> Communicator::agree_on_error(
    const std::optional<std::string>& local_error) const {
  int mine = local_error ? rank_ : size_;
  int first = min(mine);
  if (first == size_) return std::nullopt;
  std::string message = local_error ? *local_error : std::string();
  broadcast(message, first);
  return message;
}

void Communicator::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

}  // namespace gadfly::mpi
