/// @file mfm_scheme.hpp  The MFM scheme (numerics.md section 4; Hopkins 2015): the gradient loop
/// (least-squares matrix, condition number, face-closure error, limited gradients of rho, P
/// and v) and the flux loop (one Riemann problem per pair and sync point, applied to both
/// particles with the pair weights of pair_schedule.hpp, so mass, momentum and total energy are
/// conserved to round-off whatever the time bins and wake-ups).
///
/// Thermal variable: the specific internal energy u (ParticleStore::thermal). Every exchange
/// changes u by (dE - dKE) / m with dKE the exact change of the kinetic energy, i.e. the
/// conserved form E = m u + m v^2 / 2 of numerics.md 4.11 evolved through u, with the dual-
/// energy switch and GIZMO's floor u >= u_old / 2, both counted; the energy either of them
/// adds or removes is given back by the particle's neighbours in the same sync point, so that
/// the exchange conserves total energy to round-off.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/hydro/limiters/limiter_types.hpp"
#include "gadfly/hydro/mfm/mfm_pair.hpp"
#include "gadfly/hydro/mfm/neighbour_lists.hpp"
#include "gadfly/hydro/pair_loop.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/params/parameters.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace gadfly::hydro::mfm {

/// Run-time settings of the MFM scheme.
struct MfmSettings {
  PairSettings pair;               ///< gamma, face limiter, entropic switch
  double dual_energy_eta = 1e-3;   ///< MfmDualEnergyEta (Bryan et al. 1995 eta_1)
  WakeUpSettings wake;             ///< WakeUpFactor, TimeBinNeighbourMaxDelta
  bool neighbour_control = false;  ///< MfmNeighbourControl (numerics.md 2.3)
  // Stage-1 (GIZMO cell) limiter variant, numerics.md 4.6.1 (MfmSlopeLimiterTolerance): the
  // overshoot s, a factor on alpha_lim, and whether d_i = max(H_i, r_max) (else H_i).
  double limiter_overshoot = 0.0;
  double limiter_alpha_scale = 1.0;
  bool limiter_d_uses_rmax = true;
};

/// Read the MFM settings from the Hydro and Time sections.
MfmSettings read_mfm_settings(const params::ParameterSet& p);

/// Counters of one step, global over ranks after compute_fluxes (never silent).
struct MfmCounters {
  PairCounters pair;
  std::uint64_t regularised = 0;        ///< matrices regularised (N_cond >= 1e4, numerics.md 4.3)
  std::uint64_t singular = 0;           ///< singular matrices (B = 0, SPH-like faces)
  std::uint64_t dual_energy = 0;        ///< exchanges that used the primitive-rate u update
  std::uint64_t u_floor = 0;            ///< exchanges whose u was held at u_old / 2 (GIZMO floor)
  std::uint64_t energy_returned = 0;    ///< particles whose safeguard energy the neighbours took
  std::uint64_t energy_unreturned = 0;  ///< of those, not in full (a neighbour's u-half cap)
  void merge(const MfmCounters& o);
};

/// Statistics of the gradient or flux loop (this rank's timings, global counts).
struct MfmStats {
  double tree_seconds = 0;
  double loop_seconds = 0;
  long long pairs = 0;
  /// |sum_i E_i after - before| / sum_i E_i over the flux exchange of this step, E_i = m_i (u_i
  /// + v_i^2 / 2) with everything paid so far: round-off unless a counted safeguard fired.
  double exchange_energy_error = 0;
};

/// Pressure and sound speed of the listed particles from rho and the thermal variable u.
void update_pressure(particles::ParticleStore& p, const std::vector<std::size_t>& gas,
                     double gamma);

/// The gradient loop for the active particles (collective): B, N_cond, FCE, the limited
/// gradients and the signal speed for the time step (numerics.md 4.3, 4.5, 4.6, 4.10).
/// It also fills `lists` for the flux loop at tick now.
MfmStats compute_gradients(const mpi::Communicator& comm, const Box& box,
                           particles::ParticleStore& p, const std::vector<std::size_t>& active,
                           const MfmSettings& s, IntTime now, MfmCounters& counters,
                           NeighbourLists& lists);

/// The flux loop at tick now (collective): pairwise exchanges of momentum and energy, rates for
/// the prediction, signal speeds, wake-up flags of inactive partners ending after next_sync.
/// A pair for which every Riemann fall-back fails stops the run with a dump of the pair.
/// Uses `lists` where they are valid for now and active (else it walks the tree).
MfmStats compute_fluxes(const mpi::Communicator& comm, const Box& box, particles::ParticleStore& p,
                        const std::vector<std::size_t>& active, const MfmSettings& s,
                        const SyncPoint& sp, MfmCounters& counters, const NeighbourLists& lists);

/// Apply an exchange (dp, dE) to particle k of mass m with velocity v and internal energy u:
/// v += dp / m and u += (dE - dKE) / m, dKE = (v + dv / 2) . dp the exact kinetic-energy
/// change; where u would fall below eta (u + v^2/2) the primitive-rate change (dE - v . dp) / m
/// is used instead (dual energy), and u never drops below half its old value (GIZMO floor).
/// Returns the change of u; *created (if given) receives the energy the safeguards added,
/// m (du - du_conserved), which compute_fluxes takes back from the neighbours.
/// Comoving runs (numerics.md 7.4): v is the canonical w = a v_pec, dp and dE are physical, so
/// the kinetic terms use w / a and w changes by a dp / m.
/// Exposed for the conservation unit tests.
double apply_exchange(Vec3& v, double& u, double m, const Vec3& dp, double dE, double eta,
                      MfmCounters& counters, double* created = nullptr, double a = 1);

}  // namespace gadfly::hydro::mfm
