#include "gadfly/core/run_settings.hpp"

#include "gadfly/hydro/h_solver.hpp"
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
  s.domain_imbalance_tolerance = p.get_double("DomainImbalanceTolerance");
  s.time_limit_cpu = p.get_double("TimeLimitCPU");
  s.units = UnitSystem::from(p.get_double("UnitLength_in_cm"), p.get_double("UnitMass_in_g"),
                             p.get_double("UnitVelocity_in_cm_per_s"),
                             p.get_double("GravityConstantInternal"));
  s.omega0 = p.get_double("Omega0");
  s.omega_lambda = p.get_double("OmegaLambda");
  s.omega_baryon = p.get_double("OmegaBaryon");
  s.hubble_param = p.get_double("HubbleParam");
  return s;
}

DensitySettings read_density_settings(const params::ParameterSet& p) {
  DensitySettings s;
  s.des_num_ngb = p.get_double("DesNumNgb");
  if (s.des_num_ngb <= 0)
    s.des_num_ngb = kernels::recommended_neighbours<kernels::DefaultKernel<kDim>>(
        config::kHydro == config::HydroKind::MFM);
  const double dev = p.get_double("MaxNumNgbDeviation");
  s.max_num_ngb_deviation = dev > 0 ? dev : hydro::default_ngb_tolerance(s.des_num_ngb);
  s.max_hsml = p.get_double("MaxHsml");
  s.min_gas_hsml = 0;  // MinGasHsmlFractional needs the gravitational softening (later)
  return s;
}

}  // namespace gadfly
