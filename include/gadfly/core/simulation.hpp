/// @file simulation.hpp  The owning object of a run: particles, domain, outputs, logs, and one
/// method per phase of a step (DESIGN.md section 1; GADGET-4's sim class is the model).
///
/// The timeline is split into segments that end at output times (and at TimeMax): every output
/// is a sync point at which all particles are synchronised, so snapshots hold the particles
/// exactly at the requested time. Within a segment the integer timeline of numerics.md 5.2 runs
/// with power-of-two bins.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/core/run_settings.hpp"
#include "gadfly/core/run_state.hpp"
#include "gadfly/cosmology/background.hpp"
#include "gadfly/domain/decomposition.hpp"
#include "gadfly/gravity/ewald.hpp"
#include "gadfly/gravity/gravity_tree.hpp"
#include "gadfly/gravity/pm.hpp"
#include "gadfly/hydro/entropy_switch.hpp"
#include "gadfly/hydro/scheme.hpp"
#include "gadfly/io/output_schedule.hpp"
#include "gadfly/log/log_files.hpp"
#include "gadfly/log/timers.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/params/parameters.hpp"
#include "gadfly/particles/particle_store.hpp"
#include "gadfly/time/timeline.hpp"

namespace gadfly {

/// A simulation from initial conditions to TimeMax.
class Simulation {
 public:
  /// Take the checked parameters; nothing is read or written yet.
  Simulation(const mpi::Communicator& comm, params::ParameterSet params, bool overwrite);
  ~Simulation();

  /// RestartFlag 2: the ICs are snapshot `number` of OutputDir, the run starts at its time, and
  /// later snapshots are numbered from number + 1 (call before read_initial_conditions).
  void start_from_snapshot(int number);
  /// Read and check the ICs, then prepare OutputDir; throws InputError on all ranks for bad
  /// input, before anything is written.
  void read_initial_conditions();
  /// Domain decomposition, first density loop, time bins and the snapshot at TimeBegin.
  void begin_run();
  /// Instead of read_initial_conditions and begin_run (RestartFlag 1): the state of the last
  /// complete restart files in OutputDir/restartfiles (core/restart.cpp). Throws InputError on
  /// all ranks, naming the file, if there are none or one is incomplete or foreign, or if a
  /// parameter changed that may not change.
  void resume();
  /// The main loop (src/core/run.cpp), until TimeMax or a stop (restart files written).
  void run();

 private:
  // --- phases of a step (one call each in run.cpp) -------------------------------------
  bool at_segment_end() const;
  void close_segment();
  IntTime find_next_sync_point() const;
  void drift_to(IntTime ti);
  void update_domain();
  void compute_density();
  void assign_time_steps();
  void compute_hydro_forces();
  void compute_gravity(bool first);
  void compute_self_gravity(const std::vector<std::size_t>& active, bool first);
  void kick();
  void hold_frozen();
  void report_gravity() const;
  /// Self-gravity potential of every local particle at the current positions (a full walk).
  std::vector<double> current_potential();
  void finish_step();
  void write_snapshot();
  void write_statistics();
  void log_step();
  /// MaxMemSize: stop (RunError on all ranks) once a rank's peak resident memory exceeds it,
  /// naming the rank, the phase in which the peak grew, and the sizes (collective).
  void check_memory();
  /// The MEMORY line: peak resident memory per rank and per local particle (collective).
  void report_memory();
  /// Restart files and stops (GADGET-4's run control); true if the run stops now.
  bool run_control();
  /// Write this step's restart files (collective): a new generation in OutputDir/restartfiles,
  /// made current only once every rank's file is complete; the previous one is kept.
  void write_restart_files(const std::string& why);
  void apply_energy_floor();
  /// Set the synchronised u of gas particle i that has just closed its step, booking the change
  /// on the scheme's thermal variable and its drift copy (the prepaid part is kept).
  void set_synchronised_u(std::size_t i, double u);

  /// Phases of cpu.txt, in the order of the timer names given in the constructor.
  enum Phase : std::size_t {
    kDomain,
    kTreeBuild,
    kDensity,
    kHydro,
    kDrift,
    kTimeline,
    kIo,
    kLogs,
    kGravity
  };

  // --- helpers ----------------------------------------------------------------------
  void prepare_output_dir();
  /// The store's optional column sets this run needs (ICs and restart files).
  void set_column_sets();
  /// The output schedule from the parameters; the error message if they are inconsistent.
  std::optional<std::string> make_schedule();
  /// Spline support 2.8 eps of every local particle (the gravity tree's softenings).
  std::vector<double> softening_supports() const;
  void start_segment(double t_begin);
  std::vector<std::size_t> active_gas() const;
  /// Earliest end of a step over all ranks; with_new_steps: the active particles' new steps.
  IntTime earliest_step_end(bool with_new_steps) const;
  bool is_active(std::size_t i) const { return particles_.ti_end[i] == run_.ti_current; }
  double current_time() const;
  /// Whether particle i is held fixed (FrozenParticleType, FrozenParticleIDMin/Max).
  bool is_frozen(std::size_t i) const {
    const long long id = static_cast<long long>(particles_.id[i]);
    return particles_.type[i] == settings_.frozen_type ||
           (settings_.frozen_id_max > 0 && id >= settings_.frozen_id_min &&
            id <= settings_.frozen_id_max);
  }
  /// Comoving runs: the Friedmann background's tables and the ICs' velocities made canonical.
  void set_up_cosmology(bool convert_ic_velocities);
  /// Self-gravity in a periodic cube: the PM mesh (PMGRID > 0) or Ewald's table (collective).
  void set_up_periodic_gravity();
  /// Plummer-equivalent softening of type t now: its class's comoving length, at most
  /// SofteningMaxPhysClass / a in comoving runs (GADGET-4).
  double type_softening(int t) const;
  /// Plummer-equivalent softening of particle i (its type's class; adaptive gas: support / 2.8).
  double softening_of(std::size_t i) const;
  /// PM07's xi of every local particle (adaptive gas softening; -1 for collisionless ones).
  std::vector<double> adaptive_xi() const;
  /// |a| of particle i from its last force computations (gravity + hydro).
  double total_acceleration(std::size_t i) const;
  /// Whether the gravity tree is kept (refreshed) at this sync point instead of rebuilt, so that
  /// particles keep their ranks (collective; TreeDomainUpdateFrequency).
  bool keep_gravity_tree() const;
  /// The sync point at tick now for the scheme's loops (next_sync: now until known). Comoving:
  /// a tick of d ln a lasts d ln a / H(a) of physical time, evaluated at now (GIZMO's rule: the
  /// pair intervals are centred on now, so the conversion is second order; numerics.md 7.2).
  hydro::SyncPoint sync_point(IntTime now) const;
  /// TreePM: whether tick now ends the PM step, where the mesh force of every particle is
  /// computed and the long-range half-kicks are paid (numerics.md 6.3).
  bool pm_due() const { return pm_ != nullptr && run_.ti_current == run_.pm_ti_end; }
  /// The gravity kick factor between ticks t1 and t2: their time difference, or comoving
  /// K_g = int dt / a (numerics.md 7.2).
  double gravity_kick_factor(IntTime t1, IntTime t2) const;
  /// TreePM: the PM step starting now, in ticks (numerics.md 6.3: MaxSizeTimestep and, in
  /// comoving runs, GADGET's rms-displacement limit per type; 0 at a segment end).
  IntTime pm_step_ticks() const;
  /// The scale factor now (1 without comoving integration).
  double scale_factor() const { return cosmo_ ? current_time() : 1.0; }
  /// a and H now, for the gas's conversions (numerics.md 7.1).
  hydro::Expansion expansion() const;

  const mpi::Communicator& comm_;
  params::ParameterSet params_;
  RunSettings settings_;
  DensitySettings density_settings_;
  hydro::Scheme scheme_;                 ///< the hydro scheme's hooks (hydro/scheme.hpp)
  hydro::EntropySwitch entropy_switch_;  ///< EnergyEntropySwitch (numerics.md 4.11)
  gravity::GravityTree grav_tree_;       ///< kept between rebuilds (TreeDomainUpdateFrequency)
  std::unique_ptr<gravity::EwaldTable> ewald_;    ///< periodic cube without PM (PMGRID 0)
  std::unique_ptr<gravity::PmMesh> pm_;           ///< periodic cube with PMGRID > 0 (TreePM)
  std::unique_ptr<cosmology::Background> cosmo_;  ///< ComovingIntegrationOn 1 only
  bool overwrite_;

  Box box_;
  particles::ParticleStore particles_;
  domain::Decomposition decomposition_;
  std::optional<io::OutputSchedule> schedule_;
  std::unique_ptr<log::LogFiles> logs_;
  log::Timers timers_;

  time::Timeline timeline_{0, 0};
  RunState run_;  ///< the run's scalars (core/run_state.hpp), saved in restart files
  double wall_start_ = 0;
  double last_restart_wall_ = 0;       ///< when restart files were last written (or the job began)
  long long restart_generation_ = -1;  ///< number of the last generation of restart files
  int from_snapshot_ = -1;             ///< RestartFlag 2: the snapshot the run starts from
  double last_step_wall_ = 0;
};

}  // namespace gadfly
