#include "gadfly/hydro/density.hpp"

#include "gadfly/build_config.hpp"
#include "gadfly/hydro/density_loop.hpp"

namespace gadfly::hydro {

DensityStats compute_density(const mpi::Communicator& comm, const Box& box,
                             particles::ParticleStore& p, const std::vector<std::size_t>& active,
                             const DensityOptions& opts) {
  // MFM skips the SPH-only sums (a run pays nothing for physics it does not use).
  constexpr bool kSphSums = config::kHydro == config::HydroKind::SPH;
  return compute_density_impl<kDim, kernels::DefaultKernel<kDim>, kSphSums>(comm, box, p, active,
                                                                            opts);
}

}  // namespace gadfly::hydro
