#include "gadfly/core/run_settings.hpp"

#include <algorithm>

#include "gadfly/hydro/h_solver.hpp"
#include "gadfly/hydro/scheme.hpp"
#include "gadfly/kernels/kernels.hpp"

namespace gadfly {

RunSettings read_run_settings(const params::ParameterSet& p) {
  RunSettings s;
  s.parameter_file = p.source_file();
  s.init_cond_file = p.get_string("InitCondFile");
  s.output_dir = p.get_string("OutputDir");
  s.snapshot_base = p.get_string("SnapshotFileBase");
  s.num_files_per_snapshot = static_cast<int>(p.get_int("NumFilesPerSnapshot"));
  s.time_begin = p.get_double("TimeBegin");
  s.time_max = p.get_double("TimeMax");
  s.time_first_snapshot = p.get_double("TimeOfFirstSnapshot");
  s.output_list_on = p.get_bool("OutputListOn");
  s.output_list_file = p.get_string("OutputListFilename");
  s.time_bet_snapshot = p.has_value("TimeBetSnapshot") ? p.get_double("TimeBetSnapshot") : 0.0;
  s.max_size_timestep = p.get_double("MaxSizeTimestep");
  s.min_size_timestep = p.get_double("MinSizeTimestep");
  if (p.has_value("BoxSize")) s.box_size = p.get_doubles("BoxSize");
  s.ic_format = static_cast<int>(p.get_int("ICFormat"));
  s.snap_format = static_cast<int>(p.get_int("SnapFormat"));
  s.self_gravity = p.get_bool("SelfGravityOn");
  s.adaptive_gas_softening = p.get_bool("AdaptiveGasSoftening");
  s.gravity.opening = p.get_int("TypeOfOpeningCriterion") == 1 ? gravity::Opening::Relative
                                                               : gravity::Opening::Geometric;
  s.gravity.theta = p.get_double("ErrTolTheta");
  s.gravity.alpha = p.get_double("ErrTolForceAcc");
  s.grav_eta = p.get_double("ErrTolIntAccuracy");
  // GADGET-4: each type names a softening class, each class has a softening length.
  static const char* const kClassOfType[kNumTypes] = {
      "SofteningClassOfPartType0", "SofteningClassOfPartType1", "SofteningClassOfPartType2",
      "SofteningClassOfPartType3", "SofteningClassOfPartType4", "SofteningClassOfPartType5"};
  static const char* const kClassSoftening[kNumTypes] = {
      "SofteningComovingClass0", "SofteningComovingClass1", "SofteningComovingClass2",
      "SofteningComovingClass3", "SofteningComovingClass4", "SofteningComovingClass5"};
  for (int t = 0; t < kNumTypes; ++t) {
    const auto c = static_cast<int>(p.get_int(kClassOfType[t]));
    s.softening[t] = p.get_double(kClassSoftening[c]);
    s.softening_max_phys[t] = p.get_double("SofteningMaxPhysClass" + std::to_string(c));
  }
  s.domain_imbalance_tolerance = p.get_double("DomainImbalanceTolerance");
  s.top_node_factor = p.get_double("TopNodeFactor");
  s.domain_count_slack = p.get_double("DomainCountSlack");
  s.active_frac_new_decomp = p.get_double("ActivePartFracForNewDomainDecomp");
  s.tree_update_frequency = p.get_double("TreeDomainUpdateFrequency");
  s.pm_grid = static_cast<int>(p.get_int("PMGRID"));
  s.pm_asmth = p.get_double("ASMTH");
  s.pm_rcut = p.get_double("RCUT");
  s.pm_max_rms_displacement = p.get_double("MaxRMSDisplacementFac");
  s.ic_velocities_peculiar = p.get_bool("ICVelocitiesArePeculiar");
  s.time_limit_cpu = p.get_double("TimeLimitCPU");
  s.cpu_time_bet_restart_file = p.get_double("CpuTimeBetRestartFile");
  s.flush_cpu_time_diff = p.get_double("FlushCpuTimeDiff");
  s.max_mem_size_mb = p.get_int("MaxMemSize");
  s.units = UnitSystem::from(p.get_double("UnitLength_in_cm"), p.get_double("UnitMass_in_g"),
                             p.get_double("UnitVelocity_in_cm_per_s"),
                             p.get_double("GravityConstantInternal"));
  if (p.has_value("ExternalAcceleration")) {
    const std::vector<double> g = p.get_doubles("ExternalAcceleration");
    s.external.constant = true;
    s.external.g = {g[0], g[1], g[2]};
  }
  s.external.kind = static_cast<gravity::ExternalPotential>(p.get_int("ExternalPotentialType"));
  if (p.has_value("ExternalPotentialCentre")) {
    const std::vector<double> c = p.get_doubles("ExternalPotentialCentre");
    s.external.centre = {c[0], c[1], c[2]};
  }
  s.external.G = s.units.gravity_internal;
  s.external.mass = p.get_double("ExternalPotentialMass");
  s.external.scale_radius = p.get_double("ExternalPotentialScaleRadius");
  s.external.concentration = p.get_double("ExternalPotentialConcentration");
  s.external.softening = p.get_double("ExternalPotentialSoftening");
  s.frozen_type = static_cast<int>(p.get_int("FrozenParticleType"));
  s.frozen_id_min = p.get_int("FrozenParticleIDMin");
  s.frozen_id_max = p.get_int("FrozenParticleIDMax");
  s.comoving = p.get_bool("ComovingIntegrationOn");
  s.omega0 = p.get_double("Omega0");
  s.omega_lambda = p.get_double("OmegaLambda");
  s.omega_baryon = p.get_double("OmegaBaryon");
  s.hubble_param = p.get_double("HubbleParam");
  // Temperatures as specific energies (GADGET-4): InitGasTemp with the ionised mean molecular
  // weight above 1e4 K and the neutral one below; the MinGasTemp floor always neutral.
  const double gamma = p.get_double("GammaAdiabatic");
  s.init_gas_temp = p.get_double("InitGasTemp");
  if (s.init_gas_temp > 0)
    s.u_init = specific_energy_of_temperature(
        s.units, s.init_gas_temp, gamma, primordial_mean_molecular_weight(s.init_gas_temp > 1e4));
  const double t_min = p.get_double("MinGasTemp");
  s.u_floor = p.get_double("MinEgySpec");
  if (t_min > 0)
    s.u_floor =
        std::max(s.u_floor, specific_energy_of_temperature(
                                s.units, t_min, gamma, primordial_mean_molecular_weight(false)));
  return s;
}

DensitySettings read_density_settings(const params::ParameterSet& p) {
  DensitySettings s;
  s.des_num_ngb = p.get_double("DesNumNgb");
  if (s.des_num_ngb <= 0)
    s.des_num_ngb =
        kernels::recommended_neighbours<kernels::DefaultKernel<kDim>>(hydro::Scheme::kMeshless);
  const double dev = p.get_double("MaxNumNgbDeviation");
  s.max_num_ngb_deviation = dev > 0 ? dev : hydro::default_ngb_tolerance(s.des_num_ngb);
  s.max_hsml = p.get_double("MaxHsml");
  s.min_gas_hsml = 0;  // MinGasHsmlFractional needs the gravitational softening (later)
  return s;
}

}  // namespace gadfly
