/// @file entropy_switch.hpp  GIZMO's particle-level energy-entropy switch (EnergyEntropySwitch,
/// numerics.md 4.11), for SPH and MFM: a cold, gravity-dominated gas particle closing its step
/// takes the adiabatic u instead of the one its energy equation gave. The run applies it to the
/// synchronised state, as it applies the energy floor (Simulation::finish_step).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "gadfly/mpi/communicator.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace gadfly::hydro {

/// The switch, its per-step and run counters. Off: apply() is never called and the rho_sync
/// column stays unused.
class EntropySwitch {
 public:
  /// EnergyEntropySwitch and GammaAdiabatic.
  EntropySwitch(bool on, double gamma) : on_(on), gamma_(gamma) {}
  /// Whether EnergyEntropySwitch is 1.
  bool on() const { return on_; }
  /// The synchronised u of gas particle i closing its step, given the energy equation's u_new:
  /// the adiabat u_old (rho / rho_old)^(gamma - 1) where 0.01 |g| dx > max(u_old / 2, u_new),
  /// else u_new. p.rho_sync holds rho_old; records rho for the next step.
  double apply(particles::ParticleStore& p, std::size_t i, double u_old, double u_new,
               double a = 1);
  /// One log line for a step in which the switch fired (collective: counts over all ranks).
  void report_step(const mpi::Communicator& comm, long long step);
  /// The run's totals, if it ever fired.
  void report_run() const;
  /// The run's totals as bytes, and back (restart files).
  std::string run_totals() const;
  bool restore_run_totals(const std::string& bytes);

 private:
  bool on_;
  double gamma_;
  std::uint64_t step_count_ = 0;  ///< this rank's closed steps set by the switch, this step
  double step_energy_ = 0;        ///< the energy they changed (negative: removed)
  std::uint64_t run_count_ = 0;   ///< over all ranks, the whole run
  double run_energy_ = 0;
};

}  // namespace gadfly::hydro
