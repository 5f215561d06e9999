/// @file threads.hpp  Threads within a rank (OpenMP): how many, which one, and the default.
///
/// A run uses OMP_NUM_THREADS threads per rank when that variable is set and one otherwise, so
/// that `mpirun -np N gadfly` (one rank per core) never oversubscribes the cores. Loops that
/// run on threads give results independent of the thread count (docs/architecture.md,
/// "Threads"). A build without OpenMP (GADFLY_OPENMP=OFF) has one thread.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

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
/// Number of threads of the enclosing parallel region (1 outside one): what shares of work
/// split by thread number must cover.
int team_size();

/// Sort v by less, a strict *total* order (no two elements equivalent), on the threads: one
/// std::sort per thread of a contiguous block, then pairwise merges. A total order has one
/// sorted sequence, so the result is std::sort's whatever the number of threads.
template <class T, class Less>
void sort_total(std::vector<T>& v, Less less) {
  const std::size_t n_blocks = static_cast<std::size_t>(count());
  if (n_blocks < 2 || v.size() < 4096) {
    std::sort(v.begin(), v.end(), less);
    return;
  }
  std::vector<std::size_t> edge(n_blocks + 1);
  for (std::size_t b = 0; b <= n_blocks; ++b) edge[b] = v.size() * b / n_blocks;
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < n_blocks; ++b)
    std::sort(v.begin() + std::ptrdiff_t(edge[b]), v.begin() + std::ptrdiff_t(edge[b + 1]), less);
  for (std::size_t width = 1; width < n_blocks; width *= 2) {
    const std::size_t n_merges = (n_blocks + 2 * width - 1) / (2 * width);
#pragma omp parallel for schedule(static)
    for (std::size_t m = 0; m < n_merges; ++m) {
      const std::size_t b0 = 2 * width * m;
      const std::size_t b1 = std::min(b0 + width, n_blocks),
                        b2 = std::min(b0 + 2 * width, n_blocks);
      if (b1 < b2)
        std::inplace_merge(v.begin() + std::ptrdiff_t(edge[b0]),
                           v.begin() + std::ptrdiff_t(edge[b1]),
                           v.begin() + std::ptrdiff_t(edge[b2]), less);
    }
  }
}

}  // namespace gadfly::threads
