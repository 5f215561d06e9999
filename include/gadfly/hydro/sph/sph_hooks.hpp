/// @file sph_hooks.hpp  The SPH scheme's hooks for the run (scheme_hooks.hpp): entropy
/// formulation (numerics.md 3), thermal variable A = P / rho^gamma.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/hydro/density.hpp"
#include "gadfly/hydro/eos.hpp"
#include "gadfly/hydro/pair_loop.hpp"
#include "gadfly/hydro/scheme_hooks.hpp"
#include "gadfly/hydro/sph/sph_force.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/params/parameters.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace gadfly::hydro::sph {

/// The SPH scheme of scheme_hooks.hpp.
class SphScheme {
 public:
  static constexpr ThermalVariable kThermal = ThermalVariable::Entropy;
  static constexpr bool kMeshless = false;

  /// Read the SPH settings and CourantFac.
  explicit SphScheme(const params::ParameterSet& p);
  /// One line for the log.
  std::string description() const;
  /// The ideal gas of GammaAdiabatic.
  const IdealGas& eos() const { return eos_; }
  /// WakeUpFactor and TimeBinNeighbourMaxDelta.
  const WakeUpSettings& wake() const { return settings_.wake; }
  /// SPH density: rho = sum_j m_j W_ij.
  void density_options(DensityOptions& opts) const {
    opts.own_mass_density = false;
    opts.velocity_gradient = settings_.reconstruct_viscosity;  // for the viscosity's v_ij
  }
  /// Entropic function from the ICs' u, the first viscosity alpha.
  void init_gas(particles::ParticleStore& p, const std::vector<std::size_t>& gas,
                const Expansion& e) const;
  /// Pressure, Balsara switch and the Cullen & Dehnen alpha after the density loop (on the
  /// first call init_gas() has set them).
  LoopTimes after_density(const mpi::Communicator& comm, const Box& box,
                          particles::ParticleStore& p, const std::vector<std::size_t>& active,
                          const SyncPoint& sp, bool first_call) const;
  /// GADGET-2 CFL on the kernel support: dt = C H / max_j v_sig,ij (numerics.md 3.5; comoving
  /// H: the run multiplies by a).
  CflStep cfl_step(const particles::ParticleStore& p, std::size_t i) const {
    if (!(p.vsig_max[i] > 0)) return {};
    return {courant_fac_ * p.hsml[i] / p.vsig_max[i], "CFL (CourantFac H / v_sig)"};
  }
  /// The force loop (sph_force.hpp).
  LoopTimes compute_forces(const mpi::Communicator& comm, const Box& box,
                           particles::ParticleStore& p, const std::vector<std::size_t>& active,
                           const SyncPoint& sp) const;
  /// SPH drifts with the (pair-prepaid) drift velocity.
  Vec3 drift_velocity(const particles::ParticleStore& p, std::size_t i, double, double,
                      double) const {
    return p.vel[i];
  }
  /// Synchronised entropic function and u of a particle closing its step (u from the physical
  /// density rho_c / a^3: A is invariant under expansion, numerics.md 7.3).
  void synchronise(particles::ParticleStore& p, std::size_t i, double a) const {
    p.thermal_pred[i] = p.thermal[i] - p.prepaid_thermal[i];
    p.u[i] = eos_.u_of<kThermal>(p.rho[i] / (a * a * a), p.thermal_pred[i]);
  }
  /// A gravity kick changes only the velocity (entropy formulation, numerics.md 6.4).
  void gravity_kick(particles::ParticleStore&, std::size_t, const Vec3&, const Vec3&,
                    double) const {}
  /// SPH has no per-step counters.
  void report_step(long long) {}
  /// Nor run totals.
  void report_run() {}
  /// No run totals (restart files).
  std::string run_totals() const { return {}; }
  bool restore_run_totals(const std::string& bytes) { return bytes.empty(); }

 private:
  SphSettings settings_;
  IdealGas eos_;
  double courant_fac_;
};

}  // namespace gadfly::hydro::sph
