/// @file threads.hpp  Threads within a rank (OpenMP): how many, which one, and the default.
///
/// A run uses OMP_NUM_THREADS threads per rank when that variable is set and one otherwise, so
/// that `mpirun -np N gadfly` (one rank per core) never oversubscribes the cores. Loops that
/// run on threads give results independent of the thread count (docs/architecture.md,
/// "Threads"). A build without OpenMP (GADFLY_OPENMP=OFF) has one thread.
#pragma once

namespace gadfly::threads {

/// One thread's own value on cache lines of its own: per-thread buffers and counters kept side
/// by side (a std::vector of them) would otherwise share a line at their boundary, and every
/// push_back or increment of one thread would evict the other's copy (false sharing).
template <class T>
struct alignas(64) Padded {
  T value{};
};

/// Apply the default: one thread per rank unless OMP_NUM_THREADS is set. Call once at startup.
void configure_from_environment();
/// Use n threads from now on (tests; a run takes OMP_NUM_THREADS). No effect without OpenMP.
void set_count(int n);
/// Number of threads a parallel loop uses.
int count();
/// Cores this process may run on (its CPU affinity mask), 0 if unknown. mpirun binds each rank
/// to one core by default, where every thread of the rank then shares that core.
int cores_available();
/// This thread's number in the current parallel region, 0 outside one.
int id();

}  // namespace gadfly::threads
