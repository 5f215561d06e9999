/// @file threads.cpp  OpenMP queries, or one thread in a build without OpenMP.
#include "gadfly/base/threads.hpp"

#include <cstdlib>

#if defined(__linux__)  // the affinity mask is a Linux call
#include <sched.h>
#endif

#ifdef _OPENMP  // the only OpenMP-conditional code: a build without OpenMP has no omp.h
#include <omp.h>
#endif

namespace gadfly::threads {

void configure_from_environment() {
#ifdef _OPENMP
  const char* env = std::getenv("OMP_NUM_THREADS");
  if (env == nullptr || *env == '\0') omp_set_num_threads(1);
#endif
}

void set_count(int n) {
#ifdef _OPENMP
  omp_set_num_threads(n < 1 ? 1 : n);
#else
  (void)n;
#endif
}

int count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

int cores_available() {
#if defined(__linux__)
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return CPU_COUNT(&set);
#endif
  return 0;
}

int id() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

}  // namespace gadfly::threads
