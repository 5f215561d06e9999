#include "gadfly/hydro/density.hpp"

#include "gadfly/hydro/density_loop.hpp"

namespace gadfly::hydro {

DensityStats compute_density(const mpi::Communicator& comm, const Box& box,
                             particles::ParticleStore& p, const std::vector<std::size_t>& active,
                             const DensityOptions& opts) {
  return compute_density_impl<kDim, kernels::DefaultKernel<kDim>>(comm, box, p, active, opts);
}

}  // namespace gadfly::hydro
