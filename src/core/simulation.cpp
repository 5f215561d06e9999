// Simulation: setup (ICs, output directory, logs) and the outputs. The main loop is in run.cpp,
// the per-step phases in step_phases.cpp.
#include "gadfly/core/simulation.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "gadfly/base/config_info.hpp"
#include "gadfly/base/error.hpp"
#include "gadfly/build_config.hpp"
#include "gadfly/io/ic_reader.hpp"
#include "gadfly/io/snapshot_writer.hpp"
#include "gadfly/log/logger.hpp"

namespace gadfly {
namespace fs = std::filesystem;

namespace {

// The used parameter values as /Parameters attributes (GADGET-4: one attribute per key).
std::vector<io::Attribute> parameter_attributes(const params::ParameterSet& p) {
  std::vector<io::Attribute> out;
  for (const auto& u : p.used_values()) {
    if (!u.has_value) continue;
    switch (u.type) {
      case params::ValueType::Int:
      case params::ValueType::Bool:
        out.push_back({u.name, u.int_value});
        break;
      case params::ValueType::Double:
        out.push_back({u.name, u.double_value});
        break;
      case params::ValueType::String:
        out.push_back({u.name, u.text});
        break;
      case params::ValueType::DoubleList:
        out.push_back({u.name, u.doubles});
        break;
    }
  }
  return out;
}
}  // namespace

Simulation::Simulation(const mpi::Communicator& comm, params::ParameterSet params, bool overwrite)
    : comm_(comm),
      params_(std::move(params)),
      settings_(read_run_settings(params_)),
      density_settings_(read_density_settings(params_)),
      scheme_(params_),
      entropy_switch_(params_.get_int("EnergyEntropySwitch") != 0,
                      params_.get_double("GammaAdiabatic")),
      overwrite_(overwrite),
      decomposition_(domain::DomainParams{settings_.domain_count_slack,
                                          settings_.domain_imbalance_tolerance - 1.0,
                                          1.0 / settings_.top_node_factor}),
      timers_({"domain", "treebuild", "density", "hydro", "drift", "timeline", "io", "logs",
               "gravity"}) {
  log::info("HYDRO: " + scheme_.description() + " with the " + std::string(config::kKernelName) +
            " kernel, DesNumNgb " + std::to_string(density_settings_.des_num_ngb) +
            (params_.get_double("DesNumNgb") > 0 ? "" : " (the kernel's recommended number)"));
  wall_start_ = log::wall_seconds();
  last_step_wall_ = last_restart_wall_ = wall_start_;
}

Simulation::~Simulation() = default;

void Simulation::start_from_snapshot(int number) {
  io::SnapshotSpec spec;
  spec.output_dir = settings_.output_dir;
  spec.base = settings_.snapshot_base;
  spec.number = number;
  spec.num_files = 1;
  std::string path = io::snapshot_path(spec, 0);  // OutputDir/base_NNN.hdf5
  path.erase(path.size() - 5);                    // the IC reader finds .hdf5 or .k.hdf5
  settings_.init_cond_file = path;
  settings_.ic_format = 3;
  settings_.ic_velocities_peculiar = false;  // snapshots hold GADGET's u = v_pec / sqrt(a)
  from_snapshot_ = number;
}

void Simulation::read_initial_conditions() {
  log::ScopedTimer t(timers_, kIo);
  io::IcReadOptions opts;
  if (settings_.box_size) opts.box_size = *settings_.box_size;
  opts.dim = kDim;
  opts.format = settings_.ic_format;
  set_column_sets();
  io::IcData ic = io::read_initial_conditions(comm_, settings_.init_cond_file, opts, particles_);
  box_ = ic.box;
  run_.has_smoothing_lengths = ic.has_smoothing_length;
  if (from_snapshot_ >= 0) {  // the run goes on from the snapshot's time and number
    settings_.time_begin = ic.header.time;
    run_.snapshot_number = from_snapshot_ + 1;
    run_.last_snapshot_time = ic.header.time;
    log::info("RESTART: starting from snapshot " + settings_.init_cond_file + " at time " +
              log::format_g(ic.header.time, 10) + "; the next snapshot is number " +
              std::to_string(from_snapshot_ + 1));
  }

  // Checks that need both the parameters and the ICs: all ranks hold the same header.
  std::optional<std::string> err;
  const auto& n = ic.header.num_total;
  if (ic.header.entropy_ics)
    err = settings_.init_cond_file +
          ": Header/Flag_Entropy_ICs = 1 (InternalEnergy holds the "
          "entropic function) is not supported yet: expected InternalEnergy as specific energy";
  // Periodic self-gravity: Ewald's correction (gravity/ewald.hpp) is that of a cube.
  const bool cube = kDim == 3 && box_.periodic[0] && box_.periodic[1] && box_.periodic[2] &&
                    box_.len[1] == box_.len[0] && box_.len[2] == box_.len[0];
  if (!err && settings_.self_gravity && box_.any_periodic() && !cube)
    err = settings_.init_cond_file + ": the box is periodic but not a cube (BoxSize " +
          log::format_g(box_.len[0], 10) + " x " + log::format_g(box_.len[1], 10) + " x " +
          log::format_g(box_.len[2], 10) + " from " +
          (settings_.box_size ? "the parameter file" : "the IC header") +
          ") and SelfGravityOn is 1: periodic self-gravity needs a periodic cube in 3D; expected "
          "equal sides, or an open box (BoxSize 0)";
  if (!err && settings_.pm_grid > 0 && !box_.any_periodic())
    err = settings_.init_cond_file + ": the box is open and PMGRID is " +
          std::to_string(settings_.pm_grid) +
          ": TreePM needs a periodic cube; expected PMGRID 0, or BoxSize > 0 (parameter file or "
          "IC header)";
  if (!err && settings_.pm_grid > 0 &&
      settings_.pm_rcut * settings_.pm_asmth / settings_.pm_grid > 0.5)
    err = params_.source_file() + ": RCUT x ASMTH / PMGRID = " +
          log::format_g(settings_.pm_rcut * settings_.pm_asmth / settings_.pm_grid, 4) +
          " of the box: the short-range forces would reach beyond the nearest image; expected at "
          "most 0.5 (a larger PMGRID, or smaller ASMTH or RCUT)";
  if (!err) err = make_schedule();
  err = comm_.agree_on_error(err);
  if (err) throw InputError(*err);
  if (settings_.comoving && n[0] > 0 && !entropy_switch_.on())
    log::warning(
        "comoving gas without EnergyEntropySwitch: cold gas that converges supersonically, as "
        "before any caustic, is heated by the pair code's shocks (MFM's u by 100x by z = 5 in "
        "the Zel'dovich pancake); EnergyEntropySwitch 1 keeps it on its adiabat (numerics.md "
        "8.10, docs/validation-cosmology.md)");
  if (settings_.self_gravity) set_up_periodic_gravity();
  if (settings_.comoving) set_up_cosmology(true);

  std::ostringstream s;
  s << "READIC: " << ic.files.size() << " file(s), " << ic.header.flavour << " flavour; particles";
  for (int t = 0; t < kNumTypes; ++t)
    if (n[t]) s << " type " << t << ": " << n[t];
  log::info(s.str());
  if (ic.wrapped_count)
    log::info("READIC: " + std::to_string(ic.wrapped_count) +
              " particle(s) had coordinates outside the periodic box and were wrapped into it");
  if (settings_.init_gas_temp > 0) {  // GADGET-4: only where the ICs give u = 0
    long long set = 0;
    for (std::size_t i = 0; i < particles_.n_gas(); ++i)
      if (particles_.u[i] == 0) {
        particles_.u[i] = settings_.u_init;
        ++set;
      }
    log::info("READIC: InitGasTemp " + log::format_g(settings_.init_gas_temp) +
              " K, u = " + log::format_g(settings_.u_init, 10) + ", given to " +
              std::to_string(comm_.sum(set)) + " gas particle(s) whose ICs had u = 0");
  }
  if (settings_.u_floor > 0) {
    long long raised = 0;
    for (std::size_t i = 0; i < particles_.n_gas(); ++i)
      if (particles_.u[i] < settings_.u_floor) {
        particles_.u[i] = settings_.u_floor;
        ++raised;
      }
    log::info("READIC: energy floor u_min = " + log::format_g(settings_.u_floor, 17) +
              " (MinEgySpec, MinGasTemp); " + std::to_string(comm_.sum(raised)) +
              " gas particle(s) of the ICs raised to it");
  }
  if (n[0] && !run_.has_smoothing_lengths)
    log::info("READIC: no SmoothingLength in the ICs: initial guesses from the number density");
  std::ostringstream b;
  b << "READIC: box";
  if (!box_.any_periodic())
    b << " open (isolated)";
  else
    for (int d = 0; d < kDim; ++d) b << (d ? " x " : " ") << box_.len[d];
  log::info(b.str());

  prepare_output_dir();
}

void Simulation::set_column_sets() {
  hydro::DensityOptions density_opts;  // which optional gas columns the scheme needs
  scheme_.density_options(density_opts);
  particles_.with_velocity_gradient = density_opts.velocity_gradient;
  particles_.with_rho_sync = entropy_switch_.on();
  particles_.with_pm = settings_.self_gravity && settings_.pm_grid > 0;
}

std::optional<std::string> Simulation::make_schedule() {
  if (settings_.output_list_on) {  // OutputSchedule::from_list names the file in its errors
    schedule_ = io::OutputSchedule::from_list(settings_.output_list_file, settings_.time_begin,
                                              settings_.time_max);
    return std::nullopt;
  }
  try {  // its checks name the keys; the message names the file they came from
    schedule_ = io::OutputSchedule::regular(
        settings_.time_first_snapshot, settings_.time_bet_snapshot, settings_.time_begin,
        settings_.time_max, settings_.comoving);  // GADGET: a factor between outputs
  } catch (const InputError& e) {
    return params_.source_file() + ": " + e.what();
  }
  return std::nullopt;
}

void Simulation::prepare_output_dir() {
  // Only now, with parameters and ICs checked, may anything be written.
  std::optional<std::string> err;
  const fs::path dir(settings_.output_dir);
  if (comm_.is_root()) {
    std::error_code ec;
    // A complete generation of restart files (restartfiles/latest) belongs to a run that can
    // be resumed; a folder without it holds only an unfinished first write, and is replaced.
    if (fs::exists(dir / "restartfiles" / "latest") && !overwrite_ && from_snapshot_ < 0)
      err = settings_.output_dir +
            ": holds restart files of an earlier run; starting from the ICs would overwrite "
            "it: resume it (RestartFlag 1), choose another OutputDir, or pass --overwrite";
    else if (fs::exists(dir) && !fs::is_directory(dir))
      err = settings_.output_dir + ": OutputDir exists and is not a directory";
    else if (!fs::create_directories(dir, ec) && ec)
      err = settings_.output_dir + ": cannot create OutputDir: " + ec.message();
    // The earlier run's restart files, or an unfinished write; RestartFlag 2 continues that run
    // (its first restart files replace them).
    if (!err && from_snapshot_ < 0) fs::remove_all(dir / "restartfiles", ec);
    if (!err) {
      try {
        params::write_used_values(params_, (dir / "parameters-usedvalues").string());
      } catch (const std::exception& e) {
        err = e.what();
      }
    }
  }
  err = comm_.agree_on_error(err);
  if (err) throw InputError(*err);
  // RestartFlag 2 appends to the logs of the run it continues (GADGET-4), if they are there.
  const std::vector<std::int64_t> sizes = from_snapshot_ >= 0
                                              ? log::LogFiles::existing_sizes(settings_.output_dir)
                                              : std::vector<std::int64_t>{};
  logs_ = std::make_unique<log::LogFiles>(settings_.output_dir, comm_.is_root(), timers_,
                                          settings_.flush_cpu_time_diff,
                                          sizes.empty() ? nullptr : &sizes);
}

void Simulation::write_snapshot() {
  log::ScopedTimer t(timers_, kIo);
  io::SnapshotSpec spec;
  spec.output_dir = settings_.output_dir;
  spec.base = settings_.snapshot_base;
  spec.number = run_.snapshot_number;
  spec.num_files = settings_.num_files_per_snapshot;
  if (settings_.snap_format != 3) throw std::logic_error("SnapFormat: only 3 (HDF5) is accepted");
  spec.max_concurrent_io = static_cast<int>(params_.get_int("MaxFilesWithConcurrentIO"));
  spec.time = current_time();
  if (settings_.comoving) {  // GADGET: Time = a, velocities u = w / a^(3/2) = v_pec / sqrt(a)
    spec.comoving = true;
    spec.redshift = 1.0 / spec.time - 1.0;
    spec.velocity_factor = std::pow(spec.time, -1.5);
  }
  spec.box = box_;
  spec.units = settings_.units;
  spec.omega0 = settings_.omega0;
  spec.omega_lambda = settings_.omega_lambda;
  spec.omega_baryon = settings_.omega_baryon;
  spec.hubble_param = settings_.hubble_param;
  spec.parameters = parameter_attributes(params_);
  spec.config = io::build_config_attributes();
  if (params_.get_bool("OutputPotential")) spec.optional_fields.push_back("Potential");
  const bool with_acc = params_.get_bool("OutputAcceleration");
  if (with_acc) spec.optional_fields.push_back("Acceleration");
  // TreePM: the snapshot's Acceleration is short + long range (GADGET-4); acc_grav holds the
  // short range alone, so it is summed for the write and restored exactly afterwards.
  std::vector<Vec3> short_range;
  if (with_acc && particles_.with_pm) {
    short_range = particles_.acc_grav;
    for (std::size_t i = 0; i < particles_.size(); ++i)
      for (int d = 0; d < 3; ++d) particles_.acc_grav[i][d] += particles_.acc_pm[i][d];
  }
  const double t0 = log::wall_seconds();
  io::write_snapshot(comm_, spec, particles_);
  const double seconds = log::wall_seconds() - t0;
  if (!short_range.empty()) particles_.acc_grav = std::move(short_range);
  log::info("SNAPSHOT: wrote " + io::snapshot_path(spec, 0) + " at time " +
            std::to_string(spec.time) + " (" + log::format_g(seconds, 3) + " s)");
  ++run_.snapshot_number;
  run_.last_snapshot_time = spec.time;
}

double Simulation::current_time() const {
  // At a segment end the time is the output time itself, not a sum of rounded steps.
  if (run_.ti_current == time::kTimelineEnd) return run_.segment_end;
  return timeline_.time_of(run_.ti_current);
}

}  // namespace gadfly

namespace gadfly {

hydro::Expansion Simulation::expansion() const {
  hydro::Expansion e;
  if (!cosmo_) return e;
  e.a = current_time();
  e.hubble = cosmo_->hubble(e.a);
  return e;
}

hydro::SyncPoint Simulation::sync_point(IntTime now) const {
  hydro::SyncPoint sp{now, now, timeline_.tick_length(), {}};
  if (!cosmo_) return sp;
  sp.cosmo.a = timeline_.time_of(now);
  sp.cosmo.hubble = cosmo_->hubble(sp.cosmo.a);
  sp.tick /= sp.cosmo.hubble;
  return sp;
}

}  // namespace gadfly
