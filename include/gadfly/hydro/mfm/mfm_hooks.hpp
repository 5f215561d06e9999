/// @file mfm_hooks.hpp  The MFM scheme's hooks for the run (scheme_hooks.hpp): thermal
/// variable u, the gradient loop after the density loop, the flux loop, and its safeguard
/// counters (numerics.md 4).
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/base/pod_bytes.hpp"
#include "gadfly/hydro/density.hpp"
#include "gadfly/hydro/eos.hpp"
#include "gadfly/hydro/mfm/mfm_scheme.hpp"
#include "gadfly/hydro/mfm/neighbour_lists.hpp"
#include "gadfly/hydro/pair_loop.hpp"
#include "gadfly/hydro/scheme_hooks.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/params/parameters.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace gadfly::hydro::mfm {

/// The MFM scheme of scheme_hooks.hpp.
class MfmScheme {
 public:
  static constexpr ThermalVariable kThermal = ThermalVariable::InternalEnergy;
  static constexpr bool kMeshless = true;

  /// Read the MFM settings and CourantFac.
  explicit MfmScheme(const params::ParameterSet& p);
  /// One line for the log: the Riemann solver and limiters of this build.
  std::string description() const;
  /// The ideal gas of GammaAdiabatic.
  const IdealGas& eos() const { return eos_; }
  /// WakeUpFactor and TimeBinNeighbourMaxDelta.
  const WakeUpSettings& wake() const { return settings_.wake; }
  /// MFM density rho_i = m_i omega_i; GIZMO's neighbour control if asked for.
  void density_options(DensityOptions& opts) const {
    opts.own_mass_density = true;
    opts.mfm_neighbour_control = settings_.neighbour_control;
  }
  /// u is the thermal variable itself.
  void init_gas(particles::ParticleStore& p, const std::vector<std::size_t>& gas,
                const Expansion&) const {
    for (std::size_t i : gas) p.thermal[i] = p.thermal_pred[i] = p.u[i];
  }
  /// Pressure and the gradient loop (which also records the flux loop's neighbour lists).
  LoopTimes after_density(const mpi::Communicator& comm, const Box& box,
                          particles::ParticleStore& p, const std::vector<std::size_t>& active,
                          const SyncPoint& sp, bool first_call);
  /// GIZMO CFL: dt = C dx / (v_sig / 2), dx = V^(1/D) (numerics.md 5.1; comoving dx: the run
  /// multiplies by a).
  CflStep cfl_step(const particles::ParticleStore& p, std::size_t i) const {
    if (!(p.vsig_max[i] > 0)) return {};
    const double dx = std::pow(p.mass[i] / p.rho[i], 1.0 / kDim);
    return {courant_fac_ * dx / (0.5 * p.vsig_max[i]), "CFL (CourantFac dx / (v_sig / 2))"};
  }
  /// The flux loop (mfm_scheme.hpp); records the exchange's energy error.
  LoopTimes compute_forces(const mpi::Communicator& comm, const Box& box,
                           particles::ParticleStore& p, const std::vector<std::size_t>& active,
                           const SyncPoint& sp);
  /// MFM drifts the gas with its own predicted mid-interval velocity, v_sync + a (t_mid -
  /// t_sync), not with the pair-prepaid velocity: a particle whose neighbours sit in other
  /// bins has prepaid half-impulses over unequal intervals, which cancel in the sum of the
  /// forces but not in the velocity, and drifting with it broke second order across bins
  /// (sound-wave test; numerics.md 5.4 "the particle velocity used for drifting"). dt_hydro
  /// and dt_grav: what the drift interval's kick factors are (dt, or comoving int dt and K_g).
  /// TreePM: plus the long-range kick paid beyond now (pm_ahead its factor), which the
  /// synchronised velocity excludes and every other drift velocity holds (numerics.md 6.3).
  Vec3 drift_velocity(const particles::ParticleStore& p, std::size_t i, double dt_hydro,
                      double dt_grav, double pm_ahead) const {
    Vec3 v;
    for (int d = 0; d < 3; ++d)
      v[d] = p.vel_pred[i][d] + 0.5 * (p.acc_hydro[i][d] * dt_hydro + p.acc_grav[i][d] * dt_grav);
    if (p.with_pm)
      for (int d = 0; d < 3; ++d) v[d] += p.acc_pm[i][d] * pm_ahead;
    return v;
  }
  /// Synchronised u of a particle closing its step. MFM books the prepaid part as total
  /// specific energy: u = e - e_prepaid - v_sync^2/2 with e = u_mid + v_mid^2/2, so the
  /// synchronised state holds exactly what was paid (vel_pred is already synchronised).
  /// Comoving: the kinetic energies are peculiar, (w / a)^2 / 2, at scale factor a.
  void synchronise(particles::ParticleStore& p, std::size_t i, double a) const {
    double v2 = 0, w2 = 0;
    for (int d = 0; d < 3; ++d) {
      v2 += p.vel[i][d] * p.vel[i][d];
      w2 += p.vel_pred[i][d] * p.vel_pred[i][d];
    }
    const double ia2 = 1 / (a * a);
    p.thermal_pred[i] = p.thermal[i] + 0.5 * v2 * ia2 - p.prepaid_thermal[i] - 0.5 * w2 * ia2;
    p.u[i] = p.thermal_pred[i];
  }
  /// After a gravity kick of particle i (velocity and prepaid velocity were v_old and
  /// prepaid_old): E changes by the kinetic energy of the gravity kick applied to the
  /// synchronised velocity v_old - prepaid_old, i.e. as if it came before this sync point's
  /// hydro impulse, whose fluxes were computed without it (numerics.md 6.4). Measured from v_old,
  /// the cross term dv_grav . prepaid_old would book the hydro impulse paid beyond now as
  /// gravitational work: a first-order error (E + W drifted ~ dt; Evrard 9.2e-3 by t = 0.8, now
  /// 2.7e-4). So u changes only by that cross term, the hydro share of the combined kick; with no
  /// hydro impulse prepaid (a gas at rest in a uniform field) gravity leaves u unchanged. The
  /// prepaid total energy takes the kinetic change of the drift velocity minus that of the
  /// synchronised one, so synchronise() gives back the same u. Comoving: kinetic energies
  /// of w / a at scale factor a.
  void gravity_kick(particles::ParticleStore& p, std::size_t i, const Vec3& v_old,
                    const Vec3& prepaid_old, double a) const {
    double dv2 = 0, dw2 = 0, cross = 0;
    for (int d = 0; d < 3; ++d) {
      const double w_old = v_old[d] - prepaid_old[d];
      const double w_new = p.vel[i][d] - p.prepaid_vel[i][d];
      dv2 += (p.vel[i][d] - v_old[d]) * (p.vel[i][d] + v_old[d]);
      dw2 += (w_new - w_old) * (w_new + w_old);
      cross += (p.vel[i][d] - v_old[d]) * prepaid_old[d];
    }
    const double ia2 = 1 / (a * a);
    p.thermal[i] -= cross * ia2;
    p.prepaid_thermal[i] += (0.5 * (dv2 - dw2) - cross) * ia2;
  }
  /// The safeguard counters of the step, if a serious one fired (never silent).
  void report_step(long long step) { report(false, step); }
  /// The run's totals.
  void report_run() { report(true, 0); }
  /// The run's totals as bytes, and back (restart files).
  std::string run_totals() const {
    return pod_bytes(RunTotals{totals_, max_exchange_energy_error_});
  }
  bool restore_run_totals(const std::string& bytes) {
    RunTotals t;
    if (!from_pod_bytes(bytes, t)) return false;
    totals_ = t.counters;
    max_exchange_energy_error_ = t.max_exchange_energy_error;
    return true;
  }

 private:
  void report(bool final_report, long long step);

  struct RunTotals {
    MfmCounters counters;
    double max_exchange_energy_error;
  };

  MfmSettings settings_;
  IdealGas eos_;
  double courant_fac_;
  MfmCounters counters_;                  ///< safeguards of the current step
  MfmCounters totals_;                    ///< safeguards of the run
  NeighbourLists lists_;                  ///< gradient loop -> flux loop, one sync point
  double exchange_energy_error_ = 0;      ///< relative energy change of this exchange
  double max_exchange_energy_error_ = 0;  ///< largest of the run
};

}  // namespace gadfly::hydro::mfm
