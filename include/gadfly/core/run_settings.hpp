/// @file run_settings.hpp  The parameters of the run loop and output, read once at start.
///
/// Each module reads its own section of the parameter set into a small struct (DESIGN.md 4);
/// these are the ones of core/ (files, output schedule, time, domain).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "gadfly/base/types.hpp"
#include "gadfly/base/units.hpp"
#include "gadfly/gravity/external.hpp"
#include "gadfly/gravity/gravity_tree.hpp"
#include "gadfly/params/parameters.hpp"

namespace gadfly {

/// Files, output and time settings of the run loop.
struct RunSettings {
  std::string parameter_file;
  std::string init_cond_file;
  std::string output_dir;
  std::string snapshot_base;
  int num_files_per_snapshot = 1;
  double time_begin = 0, time_max = 0;
  double time_first_snapshot = 0, time_bet_snapshot = 0;
  bool output_list_on = false;
  std::string output_list_file;
  double max_size_timestep = 0, min_size_timestep = 0;
  std::optional<std::vector<double>> box_size;  ///< 1 or 3 values from the file, if given
  int ic_format = 3, snap_format = 3;  ///< ICFormat 1, 2 (GADGET binary), 3 (HDF5); snapshots HDF5
  bool self_gravity = false;           ///< SelfGravityOn
  gravity::TreeSettings gravity;       ///< opening criterion (G is set from the units at start)
  double grav_eta = 0.025;             ///< ErrTolIntAccuracy
  std::array<double, kNumTypes> softening{};           ///< Plummer-equivalent eps of each type
  std::array<double, kNumTypes> softening_max_phys{};  ///< its physical maximum (0: none)
  bool adaptive_gas_softening = false;             ///< AdaptiveGasSoftening (Price & Monaghan 2007)
  gravity::ExternalField external;                 ///< static external field (scene option)
  int frozen_type = -1;                            ///< FrozenParticleType (-1: none)
  long long frozen_id_min = 0, frozen_id_max = 0;  ///< FrozenParticleIDMin/Max (0 0: none)
  /// Whether anything is held fixed.
  bool any_frozen() const { return frozen_type >= 0 || frozen_id_max > 0; }
  /// Whether anything gravitates (self-gravity or an external field).
  bool gravity_on() const { return self_gravity || external.active(); }
  double domain_imbalance_tolerance = 1.1;
  double top_node_factor = 32;            ///< TopNodeFactor
  double domain_count_slack = 0.1;        ///< DomainCountSlack
  double active_frac_new_decomp = 0;      ///< ActivePartFracForNewDomainDecomp
  double tree_update_frequency = 0.1;     ///< TreeDomainUpdateFrequency (self-gravity)
  int pm_grid = 0;                        ///< PMGRID: TreePM mesh (periodic cube; 0 = Ewald)
  double pm_asmth = 1.25;                 ///< ASMTH: split scale in mesh cells
  double pm_rcut = 7.0;                   ///< RCUT: short-range cut in split scales
  double pm_max_rms_displacement = 0.25;  ///< MaxRMSDisplacementFac (the PM step)
  bool ic_velocities_peculiar = false;    ///< ICVelocitiesArePeculiar (comoving ICs)
  double time_limit_cpu = 1e9;            ///< TimeLimitCPU, s
  double cpu_time_bet_restart_file = 0;   ///< CpuTimeBetRestartFile, s (0: none in between)
  double flush_cpu_time_diff = 0;         ///< FlushCpuTimeDiff, s
  long long max_mem_size_mb = 0;          ///< MaxMemSize per rank (0 = no limit)
  double init_gas_temp = 0;               ///< InitGasTemp, K (0 = off)
  double u_init = 0;                      ///< its specific energy (internal units)
  double u_floor = 0;                     ///< max(MinEgySpec, u(MinGasTemp)), internal units
  UnitSystem units;
  double omega0 = 0, omega_lambda = 0, omega_baryon = 0, hubble_param = 1;
  bool comoving = false;  ///< ComovingIntegrationOn: times are scale factors (numerics.md 7)
};

/// Settings of the density loop (numerics.md 2.2).
struct DensitySettings {
  double des_num_ngb = 32;
  double max_num_ngb_deviation = 0.05;
  double max_hsml = 0;
  double min_gas_hsml = 0;
};

/// Read the core sections from the parameters.
RunSettings read_run_settings(const params::ParameterSet& p);
/// Read the density settings (MaxNumNgbDeviation 0 => max(DesNumNgb/640, 0.05)).
DensitySettings read_density_settings(const params::ParameterSet& p);

}  // namespace gadfly
