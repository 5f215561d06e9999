/// @file particle_store.hpp  Particle data as structure of arrays (DESIGN.md section 5).
///
/// One contiguous column per field. Columns in the "all" set have one entry per local particle;
/// gas columns have one entry per local gas particle. Gas particles are always stored first, so
/// gas particle i has index i in both sets (GADGET's P[] / SphP[] convention).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gadfly/base/types.hpp"
#include "gadfly/build_config.hpp"

namespace gadfly::particles {

/// Local particles of one rank.
class ParticleStore {
 public:
  // --- every particle --------------------------------------------------------------------
  std::vector<Vec3> pos;              ///< position (double precision, inside the box if periodic)
  std::vector<Vec3> vel;              ///< velocity (GADGET convention in comoving runs)
  std::vector<double> mass;           ///< particle mass
  std::vector<ParticleId> id;         ///< unique 64-bit ID
  std::vector<std::int8_t> type;      ///< GADGET type 0..5; gas (0) stored first
  std::vector<std::uint64_t> key;     ///< Peano-Hilbert key (domain decomposition)
  std::vector<float> cost;            ///< measured work of the last force/density evaluation
  std::vector<std::int8_t> time_bin;  ///< power-of-two bin of the current step (numerics.md 5.2)
  std::vector<IntTime> ti_begin;      ///< integer time at which the current step began
  std::vector<IntTime> ti_end;        ///< end of the current step (earlier than scheduled if woken)
  std::vector<IntTime> ti_wake;       ///< when the current step was cut short by a wake-up, or -1
  std::vector<IntTime> ti_end_new;    ///< end of the step being assigned at this sync point
  std::vector<Vec3> vel_pred;         ///< velocity at the current time (predicted if inactive)
  std::vector<Vec3> prepaid_vel;      ///< velocity change already paid beyond the last sync
  std::vector<Vec3> acc_grav;         ///< gravitational acceleration of the last evaluation
  std::vector<double> potential;      ///< gravitational potential of the last evaluation
  std::vector<Vec3> acc_pm;           ///< TreePM: long-range acceleration of the last PM step
  std::vector<double> potential_pm;   ///< TreePM: long-range potential of the last PM step
  // --- gas only --------------------------------------------------------------------------
  std::vector<double> u;         ///< specific internal energy
  std::vector<double> hsml;      ///< kernel support radius H (GADGET "SmoothingLength")
  std::vector<double> rho;       ///< density
  std::vector<double> omega;     ///< grad-h factor f_i (numerics.md 2.1)
  std::vector<double> div_v;     ///< velocity divergence (numerics.md 2.5)
  std::vector<Vec3> curl_v;      ///< velocity curl
  std::vector<double> num_ngb;   ///< effective neighbour number N_i (numerics.md 1.2)
  std::vector<double> drho_dh;   ///< d rho_i / d H_i (for the grad-h terms, numerics.md 2.4)
  std::vector<double> vsig_max;  ///< largest pair signal speed seen by the particle
  std::vector<std::int8_t> min_ngb_bin;  ///< smallest time bin among the neighbours
  std::vector<double> thermal_pred;      ///< thermal variable now (predicted if inactive)
  std::vector<double> pressure;          ///< pressure now
  std::vector<double> sound_speed;       ///< sound speed now
  std::vector<Vec3> acc_hydro;           ///< hydrodynamic acceleration of the last evaluation
  std::vector<double> dthermal_dt;      ///< rate of change of the thermal variable, last evaluation
  std::vector<std::int8_t> wake_flag;   ///< set by a neighbour: cut the current step short
  std::vector<double> prepaid_thermal;  ///< thermal-variable change paid beyond the last sync
  /// The evolved thermal variable, including what was paid beyond the last sync: the entropic
  /// function A = P / rho^gamma for SPH, the specific internal energy u for MFM.
  std::vector<double> thermal;
  std::vector<double> balsara;     ///< Balsara (1995) switch f_B
  std::vector<double> alpha;       ///< viscosity alpha (Cullen & Dehnen 2010 switch)
  std::vector<double> div_v_prev;  ///< div v of the previous density loop (for d(div v)/dt)
  std::vector<double> shock_r;     ///< R_i = sum_j sign(div v_j) m_j W_ij / rho_i (CD10)
  std::vector<double> grav_xi;     ///< PM07 xi of adaptive gas softening, last active step
  std::vector<double> rho_sync;    ///< density when the current step began (entropy switch;
                                   ///< held only with with_rho_sync)

  // --- gas, MFM only (empty in SPH builds: a run pays nothing for a scheme it does not use) ---
  std::vector<Sym3> gradmat;   ///< least-squares matrix B_i = E_i^-1 (numerics.md 4.3)
  std::vector<double> n_cond;  ///< condition number of E_i after regularisation
  std::vector<double> fce;     ///< face-closure error FCE_i (numerics.md 4.3)
  std::vector<Vec3> grad_rho;  ///< limited gradient of rho (numerics.md 4.5-4.6)
  std::vector<Vec3> grad_p;    ///< limited gradient of P
  std::vector<Mat3> grad_vel;  ///< gradients of v: grad_vel[i][k] = grad v_k (MFM: limited)

  /// SPH builds: hold grad_vel too (ViscosityReconstruction); set before the first resize.
  bool with_velocity_gradient = false;
  /// Hold rho_sync (EnergyEntropySwitch); set before the first resize.
  bool with_rho_sync = false;
  /// Hold acc_pm and potential_pm (TreePM, PMGRID > 0); set before the first resize.
  bool with_pm = false;

  /// Number of local particles of every type.
  std::size_t size() const { return pos.size(); }
  /// Number of local gas particles (indices 0 .. n_gas()-1).
  std::size_t n_gas() const { return u.size(); }
  /// Resize all columns: n particles of which the first n_gas are gas.
  void resize(std::size_t n, std::size_t n_gas);
  /// Local count of particles of each type.
  std::array<std::uint64_t, kNumTypes> count_by_type() const;

  /// Call f(name, column) for every all-particle column (a std::vector<T>&, named as the member):
  /// resize, permute, the exchange and the restart files iterate here, so a column listed here
  /// is moved and saved everywhere (tests/unit/test_restart.cpp checks that none is missing).
  template <class F>
  void for_each_column(F&& f) {
    f("pos", pos);
    f("vel", vel);
    f("mass", mass);
    f("id", id);
    f("type", type);
    f("key", key);
    f("cost", cost);
    f("time_bin", time_bin);
    f("ti_begin", ti_begin);
    f("ti_end", ti_end);
    f("ti_wake", ti_wake);
    f("ti_end_new", ti_end_new);
    f("vel_pred", vel_pred);
    f("prepaid_vel", prepaid_vel);
    f("acc_grav", acc_grav);
    f("potential", potential);
    if (with_pm) {
      f("acc_pm", acc_pm);
      f("potential_pm", potential_pm);
    }
  }
  /// Call f(name, column) for every gas-only column (as for_each_column).
  template <class F>
  void for_each_gas_column(F&& f) {
    f("u", u);
    f("hsml", hsml);
    f("rho", rho);
    f("omega", omega);
    f("div_v", div_v);
    f("curl_v", curl_v);
    f("num_ngb", num_ngb);
    f("drho_dh", drho_dh);
    f("vsig_max", vsig_max);
    f("min_ngb_bin", min_ngb_bin);
    f("thermal_pred", thermal_pred);
    f("pressure", pressure);
    f("sound_speed", sound_speed);
    f("acc_hydro", acc_hydro);
    f("dthermal_dt", dthermal_dt);
    f("wake_flag", wake_flag);
    f("prepaid_thermal", prepaid_thermal);
    f("thermal", thermal);
    f("balsara", balsara);
    f("alpha", alpha);
    f("div_v_prev", div_v_prev);
    f("shock_r", shock_r);
    f("grav_xi", grav_xi);
    if (with_rho_sync) f("rho_sync", rho_sync);
    if constexpr (config::kHydro == config::HydroKind::MFM) {
      f("gradmat", gradmat);
      f("n_cond", n_cond);
      f("fce", fce);
      f("grad_rho", grad_rho);
      f("grad_p", grad_p);
    }
    if (config::kHydro == config::HydroKind::MFM || with_velocity_gradient) f("grad_vel", grad_vel);
  }

  /// Reorder: new particle k is old particle order[k]. The order must keep gas first, i.e.
  /// order[k] < n_gas() exactly for k < n_gas().
  void permute(const std::vector<std::size_t>& order);
  /// Append the particles of other (same optional column sets), keeping gas first: this
  /// store's gas, other's gas, this store's other particles, other's.
  void append(ParticleStore& other);
};

}  // namespace gadfly::particles
