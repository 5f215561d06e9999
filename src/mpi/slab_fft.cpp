// Distributed 3D FFT with FFTW3's MPI interface (see slab_fft.hpp).
#include "gadfly/mpi/slab_fft.hpp"

#include <fftw3-mpi.h>
#include <mpi.h>

#include <algorithm>

#include "gadfly/base/error.hpp"
#include "gadfly/base/threads.hpp"

namespace gadfly::mpi {

SlabFft3d::SlabFft3d(const Communicator& comm, int n) : n_(n), pad_(2 * (n / 2 + 1)) {
  static bool initialised = false;  // once per process, after MPI_Init: threads first
  if (!initialised) {
    if (!fftw_init_threads()) GADFLY_FATAL("PM mesh: FFTW could not start its threads");
    fftw_mpi_init();
    initialised = true;
  }
  // The transforms on the rank's threads. FFTW shares the independent 1D transforms of each
  // stage out over its threads, each with the codelets of the serial plan, so the mesh does not
  // depend on the thread count. FFTW does not promise it: SlabFft.TransformsDoNotDependOnThe-
  // ThreadCount and TreePm.ForcesDoNotDependOnTheThreadCount check it bit for bit.
  fftw_plan_with_nthreads(threads::count());
  ptrdiff_t local_n0 = 0, local_0_start = 0;
  const ptrdiff_t alloc =
      fftw_mpi_local_size_3d(n, n, n / 2 + 1, MPI_COMM_WORLD, &local_n0, &local_0_start);
  nx_ = int(local_n0);
  x0_ = int(local_0_start);
  data_ = fftw_alloc_real(std::size_t(2 * std::max<ptrdiff_t>(alloc, 1)));
  if (!data_) GADFLY_FATAL("PM mesh: could not allocate the FFT slab");
  std::fill(data_, data_ + 2 * std::max<ptrdiff_t>(alloc, 1), 0.0);
  auto* c = reinterpret_cast<fftw_complex*>(data_);
  plan_forward_ = fftw_mpi_plan_dft_r2c_3d(n, n, n, data_, c, MPI_COMM_WORLD, FFTW_ESTIMATE);
  plan_backward_ = fftw_mpi_plan_dft_c2r_3d(n, n, n, c, data_, MPI_COMM_WORLD, FFTW_ESTIMATE);
  if (!plan_forward_ || !plan_backward_) GADFLY_FATAL("PM mesh: FFTW could not plan the FFT");
  rank_planes_ = comm.allgather<long long>(nx_);
}

SlabFft3d::~SlabFft3d() {
  fftw_destroy_plan(static_cast<fftw_plan>(plan_forward_));
  fftw_destroy_plan(static_cast<fftw_plan>(plan_backward_));
  fftw_free(data_);
}

void SlabFft3d::forward() {
  fftw_execute(static_cast<fftw_plan>(plan_forward_));
}

void SlabFft3d::backward() {
  fftw_execute(static_cast<fftw_plan>(plan_backward_));
}

void SlabFft3d::sum_into_slab(const std::vector<double>& full) {
  const std::size_t plane = std::size_t(n_) * n_;
  std::vector<int> counts(rank_planes_.size());
  for (std::size_t r = 0; r < counts.size(); ++r) counts[r] = int(rank_planes_[r] * plane);
  std::vector<double> slab(std::size_t(nx_) * plane);
  MPI_Reduce_scatter(full.data(), slab.data(), counts.data(), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  for (int lx = 0; lx < nx_; ++lx)
    for (int y = 0; y < n_; ++y)
      std::copy_n(&slab[(std::size_t(lx) * n_ + y) * n_], n_, &real(lx, y, 0));
}

void SlabFft3d::gather_full(std::vector<double>& full) const {
  const std::size_t plane = std::size_t(n_) * n_;
  std::vector<double> slab(std::size_t(nx_) * plane);
  for (int lx = 0; lx < nx_; ++lx)
    for (int y = 0; y < n_; ++y)
      std::copy_n(&data_[(std::size_t(lx) * n_ + y) * pad_], n_,
                  &slab[(std::size_t(lx) * n_ + y) * n_]);
  std::vector<int> counts(rank_planes_.size()), displs(rank_planes_.size());
  int offset = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    counts[r] = int(rank_planes_[r] * plane);
    displs[r] = offset;
    offset += counts[r];
  }
  full.resize(plane * n_);
  MPI_Allgatherv(slab.data(), int(slab.size()), MPI_DOUBLE, full.data(), counts.data(),
                 displs.data(), MPI_DOUBLE, MPI_COMM_WORLD);
}

}  // namespace gadfly::mpi
