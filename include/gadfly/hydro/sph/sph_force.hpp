/// @file sph_force.hpp  The SPH scheme (numerics.md section 3): pressure from the entropic
/// function, the time-step limiter pass (wake-ups) and the force loop.
///
/// The force loop evaluates each pair with at least one active member exactly once and applies
/// the impulse to both particles, weighted by the interval the pair pays for (pair_schedule.hpp),
/// so momentum is conserved to round-off whatever the time bins and wake-ups.
#pragma once

#include <cstddef>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/hydro/pair_loop.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/params/parameters.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace gadfly::hydro::sph {

/// Run-time settings of the SPH scheme.
struct SphSettings {
  double gamma = 5.0 / 3.0;    ///< adiabatic index
  double alpha_visc = 1.0;     ///< ArtBulkViscConst
  int viscosity_switch = 1;    ///< 0 constant alpha, 1 Balsara (1995), 2 Cullen & Dehnen (2010)
  double alpha_max = 2.0;      ///< ViscosityAlphaMax (CD10)
  double alpha_min = 0.05;     ///< ViscosityAlphaMin (CD10)
  double decay_length = 0.05;  ///< ViscosityDecayLength (CD10)
  double alpha_cond = 0.25;    ///< ArtCondConstant (relative to the viscosity alpha)
  bool reconstruct_viscosity = false;  ///< ViscosityReconstruction (reconstructed v_ij)
  WakeUpSettings wake;                 ///< WakeUpFactor, TimeBinNeighbourMaxDelta
};

/// Read the SPH settings from the Hydro and Time sections of the parameters.
SphSettings read_sph_settings(const params::ParameterSet& p);

/// Statistics of one force evaluation (this rank).
struct ForceStats {
  long long pairs = 0;  ///< pair interactions evaluated
  double tree_seconds = 0;
  double loop_seconds = 0;
};

/// Entropic function, pressure and sound speed of the listed particles from u (first step).
/// Comoving (numerics.md 7.3): A = P / rho^gamma of the physical density rho_c / a^3.
void init_entropy(particles::ParticleStore& p, const std::vector<std::size_t>& gas, double gamma,
                  const Expansion& e = {});
/// Pressure and sound speed from the current entropic function and density, and the Balsara
/// switch. Comoving: the store's P_c = a^3 P (pair_loop.hpp), the switch of the physical flow,
/// div v = div_x w / a^2 + 3 H and curl v = curl_x w / a^2 (numerics.md 7.3).
void update_pressure(particles::ParticleStore& p, const std::vector<std::size_t>& gas, double gamma,
                     const Expansion& e = {});

/// Cullen & Dehnen (2010) update of the viscosity alpha of the active particles after the
/// density loop (numerics.md 3.3); dt[k] is the length of the step that ends now for active[k].
/// Comoving: the physical divergence and curl, and the physical H (numerics.md 7.3).
void update_viscosity_alpha(particles::ParticleStore& p, const std::vector<std::size_t>& active,
                            const std::vector<double>& dt, const SphSettings& s,
                            const Expansion& e = {});

/// The force loop at tick now (collective): accelerations, entropy rates, signal speeds, the
/// pairwise impulses on velocities and entropic functions, and the wake-up flags of inactive
/// partners (numerics.md 5.5: signal speed above wake_factor times their own, or more than
/// max_bin_delta bins above the active side's new bin) that end later than next_sync.
ForceStats compute_forces(const mpi::Communicator& comm, const Box& box,
                          particles::ParticleStore& p, const std::vector<std::size_t>& active,
                          const SphSettings& s, const SyncPoint& sp);

}  // namespace gadfly::hydro::sph
