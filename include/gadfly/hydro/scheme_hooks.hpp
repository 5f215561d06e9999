/// @file scheme_hooks.hpp  What the run asks of a hydro scheme (DESIGN.md section 8), and the
/// small types its hooks return. Each scheme is a class with these members (SphScheme in
/// sph/sph_hooks.hpp, MfmScheme in mfm/mfm_hooks.hpp); hydro/scheme.hpp names the one this
/// build compiles, so core/ calls hooks and never a scheme by name:
///
///   static constexpr ThermalVariable kThermal   what ParticleStore::thermal holds
///   static constexpr bool kMeshless             MFM-style density and neighbour numbers
///   Scheme(const params::ParameterSet&)         read its parameters
///   description()                               one line for the log
///   eos(), wake()                               equation of state; time-step limiter settings
///   density_options(opts)                       its switches of the shared density loop
///   init_gas(p, gas)                            first call: thermal variable from the ICs' u
///   after_density(comm, box, p, active, sp)     pressure, gradients, switches (returns timings)
///   cfl_step(p, i)                              its Courant step of gas particle i
///   compute_forces(comm, box, p, active, sp)    the pair loop (impulses, rates, wake-ups)
///   drift_velocity(p, i, dt)                    velocity a gas particle drifts with
///   synchronise(p, i)                           synchronised thermal state when a step closes
///   report_step(step), report_run()             its counters, if any
///   run_totals(), restore_run_totals(bytes)     the run's counters for restart files
#pragma once

#include <cmath>

namespace gadfly::hydro {

/// Timings of a scheme's loop (this rank).
struct LoopTimes {
  double tree_seconds = 0;
  double loop_seconds = 0;
};

/// A scheme's Courant step of one particle and the name of the criterion.
struct CflStep {
  double dt = HUGE_VAL;  ///< +inf where the particle has no signal speed yet
  const char* criterion = "";
};

}  // namespace gadfly::hydro
