// The phases of one step of Simulation (called from run.cpp in this order).
#include <algorithm>
#include <cmath>

#include "gadfly/core/error.hpp"
#include "gadfly/core/simulation.hpp"
#include "gadfly/hydro/density.hpp"
#include "gadfly/hydro/mfm/mfm_scheme.hpp"
#include "gadfly/log/logger.hpp"
#include "gadfly/tree/geometry.hpp"

namespace gadfly {
namespace {
constexpr bool kMfm = config::kHydro == config::HydroKind::MFM;
}  // namespace

void Simulation::start_segment(double t_begin) {
  segment_begin_ = t_begin;
  segment_end_ = settings_.time_max;
  if (auto next = schedule_->next_after(t_begin); next && *next < segment_end_)
    segment_end_ = *next;
  timeline_ = time::Timeline(segment_begin_, segment_end_);
  ti_current_ = 0;
  // Every particle starts a zero-length step (bin 0) at the segment's first tick, so all are
  // active there and no pair has anything prepaid (numerics.md 5.2, 5.4).
  std::fill(particles_.ti_begin.begin(), particles_.ti_begin.end(), 0);
  std::fill(particles_.ti_end.begin(), particles_.ti_end.end(), 0);
  std::fill(particles_.ti_wake.begin(), particles_.ti_wake.end(), -1);
  std::fill(particles_.time_bin.begin(), particles_.time_bin.end(), 0);
}

bool Simulation::at_segment_end() const {
  return ti_current_ == stop_tick() || timeline_.empty();
}

void Simulation::close_segment() {
  const double t = segment_end_;
  const auto k = schedule_->first_index_at_or_after(t);
  const bool output_due = k && schedule_->time_of(*k) == t;
  // GADGET-2 convention: a last snapshot at TimeMax, unless one was just written there.
  const bool final_due = t >= settings_.time_max;
  if ((output_due || final_due) && last_snapshot_time_ != t) write_snapshot();
  if (t >= settings_.time_max) return;
  start_segment(t);
  compute_density();
  assign_time_steps();
  compute_hydro_forces();
  finish_step();
  // No progress line: this completes the sync point whose line was printed when it was reached
  // (the pairs paid their arrears then, and their first half-kicks now).
}

IntTime Simulation::find_next_sync_point() const {
  return earliest_step_end(false);
}

IntTime Simulation::earliest_step_end(bool with_new_steps) const {
  IntTime next = time::kTimelineEnd;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    next = std::min(
        next, with_new_steps && is_active(i) ? particles_.ti_end_new[i] : particles_.ti_end[i]);
  return comm_.min(static_cast<long long>(next));
}

void Simulation::drift_to(IntTime ti) {
  log::ScopedTimer t(timers_, kDrift);
  const double t_old = current_time();
  const double t_new = ti == time::kTimelineEnd ? segment_end_ : timeline_.time_of(ti);
  const double dt = t_new - t_old;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    Vec3& x = particles_.pos[i];
    Vec3 v = particles_.vel[i];
    if (kMfm && i < particles_.n_gas()) {
      // MFM drifts the gas with its own predicted mid-interval velocity, v_sync + a (t_mid -
      // t_sync), not with the pair-prepaid velocity: a particle whose neighbours sit in other
      // bins has prepaid half-impulses over unequal intervals, which cancel in the sum of the
      // forces but not in the velocity, and drifting with it broke second order across bins
      // (sound-wave test; numerics.md 5.4 "the particle velocity used for drifting").
      for (int d = 0; d < 3; ++d)
        v[d] = particles_.vel_pred[i][d] + 0.5 * particles_.acc_hydro[i][d] * dt;
    }
    for (int d = 0; d < kDim; ++d) {
      x[d] += v[d] * dt;
      if (box_.periodic[d]) {
        const double L = box_.len[d];
        // Wrap into [0, L); the second test catches x == L after rounding of a tiny negative x.
        if (x[d] >= L || x[d] < 0) x[d] -= L * std::floor(x[d] / L);
        if (x[d] >= L) x[d] -= L;
      }
    }
  }
  // Predicted state of the gas for use as neighbours (numerics.md 5.3 step 1, GIZMO): velocity
  // and entropic function from the last rates (entropy at most halved), density and H from div v.
  const double h_cap = tree::max_search_radius<kDim>(box_);
  const double gamma = sph_settings_.gamma;
  for (std::size_t i = 0; i < particles_.n_gas(); ++i) {
    for (int d = 0; d < 3; ++d) particles_.vel_pred[i][d] += particles_.acc_hydro[i][d] * dt;
    particles_.thermal_pred[i] =
        std::max(0.5 * particles_.thermal_pred[i],
                 particles_.thermal_pred[i] + particles_.dthermal_dt[i] * dt);
    const double phi = std::clamp(particles_.div_v[i] * dt, -0.3, 0.3);
    particles_.rho[i] *= std::exp(-phi);
    particles_.hsml[i] = std::min(particles_.hsml[i] * std::exp(phi / kDim), h_cap);
    particles_.pressure[i] = kMfm ? (gamma - 1) * particles_.rho[i] * particles_.thermal_pred[i]
                                  : particles_.thermal_pred[i] * std::pow(particles_.rho[i], gamma);
    particles_.sound_speed[i] = std::sqrt(gamma * particles_.pressure[i] / particles_.rho[i]);
  }
  ti_current_ = ti;
}

void Simulation::update_domain() {
  log::ScopedTimer t(timers_, kDomain);
  domain::BalanceReport r;
  // GADGET-4: the balance is tested (and the decomposition redone) only at sync points where
  // at least ActivePartFracForNewDomainDecomp of all particles are active.
  bool test_balance = true;
  if (settings_.active_frac_new_decomp > 0) {
    long long counts[2] = {0, static_cast<long long>(particles_.size())};
    for (std::size_t i = 0; i < particles_.size(); ++i) counts[0] += is_active(i) ? 1 : 0;
    comm_.allreduce(counts, 2, mpi::Op::Sum);
    test_balance = counts[0] >= settings_.active_frac_new_decomp * static_cast<double>(counts[1]);
  }
  const bool first = decomposition_.splits().empty();
  if (first || (test_balance && decomposition_.needs_rebalance(comm_, particles_))) {
    r = decomposition_.decompose(comm_, box_, particles_);
    if (!first)
      log::info("DOMAIN: new decomposition at step " + std::to_string(step_) + " (max/mean cost " +
                std::to_string(r.cost_imbalance) + " after it)");
  } else
    r = decomposition_.exchange_after_drift(comm_, particles_);
  logs_->domain(step_, current_time(), r.count_imbalance, r.cost_imbalance);
}

std::vector<std::size_t> Simulation::active_gas() const {
  std::vector<std::size_t> a;
  for (std::size_t i = 0; i < particles_.n_gas(); ++i)
    if (is_active(i)) a.push_back(i);
  return a;
}

void Simulation::compute_density() {
  const auto active = active_gas();
  hydro::DensityOptions opts;
  opts.des_num_ngb = density_settings_.des_num_ngb;
  opts.max_num_ngb_deviation = density_settings_.max_num_ngb_deviation;
  opts.max_hsml = density_settings_.max_hsml;
  opts.min_hsml = density_settings_.min_gas_hsml;
  opts.guess_hsml = !has_smoothing_lengths_;
  opts.own_mass_density = kMfm;
  opts.mfm_neighbour_control = kMfm && mfm_settings_.neighbour_control;
  if (!gas_initialised_) {  // sound speeds from u for the first signal speeds
    for (std::size_t i = 0; i < particles_.n_gas(); ++i) {
      particles_.vel_pred[i] = particles_.vel[i];
      particles_.sound_speed[i] =
          std::sqrt(sph_settings_.gamma * (sph_settings_.gamma - 1) * particles_.u[i]);
    }
  }
  for (std::size_t i : active) particles_.div_v_prev[i] = particles_.div_v[i];
  const hydro::DensityStats st = hydro::compute_density(comm_, box_, particles_, active, opts);
  timers_.add(kTreeBuild, st.tree_seconds);
  timers_.add(kDensity, st.loop_seconds);
  if (st.at_limit > 0)
    log::warning("DENSITY: " + std::to_string(st.at_limit) +
                 " particle(s) stopped at the "
                 "smoothing-length limit (MaxHsml or half the periodic box) with N != DesNumNgb");
  has_smoothing_lengths_ = true;
  log::ScopedTimer t(timers_, kHydro);
  if constexpr (kMfm) {
    if (!gas_initialised_) {
      for (std::size_t i : active)
        particles_.thermal[i] = particles_.thermal_pred[i] = particles_.u[i];
      gas_initialised_ = true;
    }
    hydro::mfm::update_pressure(particles_, active, mfm_settings_.pair.gamma);
    const auto st = hydro::mfm::compute_gradients(comm_, box_, particles_, active, mfm_settings_,
                                                  ti_current_, mfm_counters_, mfm_lists_);
    timers_.add(kTreeBuild, st.tree_seconds);
    for (std::size_t i = particles_.n_gas(); i < particles_.size(); ++i) particles_.cost[i] = 1;
    return;
  }
  if (!gas_initialised_) {
    hydro::sph::init_entropy(particles_, active, sph_settings_.gamma);
    for (std::size_t i : active)
      particles_.alpha[i] =
          sph_settings_.viscosity_switch == 2 ? sph_settings_.alpha_min : sph_settings_.alpha_visc;
    gas_initialised_ = true;
  } else {
    hydro::sph::update_pressure(particles_, active, sph_settings_.gamma);
    if (sph_settings_.viscosity_switch == 2) {
      std::vector<double> dt(active.size());
      for (std::size_t k = 0; k < active.size(); ++k)
        dt[k] = (ti_current_ - particles_.ti_begin[active[k]]) * timeline_.tick_length();
      hydro::sph::update_viscosity_alpha(particles_, active, dt, sph_settings_);
    }
  }
  for (std::size_t i = particles_.n_gas(); i < particles_.size(); ++i) particles_.cost[i] = 1;
}

void Simulation::assign_time_steps() {
  log::ScopedTimer t(timers_, kTimeline);
  const bool segment_end = ti_current_ == stop_tick();
  const bool limiter = sph_settings_.wake_factor > 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (!is_active(i)) continue;
    if (segment_end) {  // no new step in this segment: the pairs pay their arrears only
      particles_.ti_end_new[i] = ti_current_;
      continue;
    }
    double dt = settings_.max_size_timestep;
    const char* criterion = "MaxSizeTimestep";
    const bool gas = i < particles_.n_gas();
    if (kMfm && gas && particles_.vsig_max[i] > 0) {
      // GIZMO CFL: dt = C dx / (v_sig / 2), dx = V^(1/D) (numerics.md 5.1).
      const double dx = std::pow(particles_.mass[i] / particles_.rho[i], 1.0 / kDim);
      const double dt_cfl = courant_fac_ * dx / (0.5 * particles_.vsig_max[i]);
      if (dt_cfl < dt) {
        dt = dt_cfl;
        criterion = "CFL (CourantFac dx / (v_sig / 2))";
      }
    } else if (gas && particles_.vsig_max[i] > 0) {
      // GADGET-2 CFL on the kernel support: dt = C H / max_j v_sig,ij (numerics.md 3.5).
      const double dt_cfl = courant_fac_ * particles_.hsml[i] / particles_.vsig_max[i];
      if (dt_cfl < dt) {
        dt = dt_cfl;
        criterion = "CFL (CourantFac H / v_sig)";
      }
    }
    if (settings_.min_size_timestep > 0 && dt < settings_.min_size_timestep) {
      const Vec3& x = particles_.pos[i];
      GADFLY_FATAL("particle ID " + std::to_string(particles_.id[i]) + " at (" +
                   std::to_string(x[0]) + ", " + std::to_string(x[1]) + ", " +
                   std::to_string(x[2]) + ") wants a step " + std::to_string(dt) +
                   " below MinSizeTimestep " + std::to_string(settings_.min_size_timestep) +
                   " (criterion: " + criterion + ")");
    }
    int bin = timeline_.bin_for_step(dt);
    // SWIFT's neighbour bin rule: at most max_bin_delta bins above the smallest neighbour.
    if (gas && limiter && particles_.min_ngb_bin[i] > 0)
      bin = std::min(bin, particles_.min_ngb_bin[i] + sph_settings_.max_bin_delta);
    bin = time::Timeline::aligned_bin(ti_current_, std::max(bin, 1));
    // A run limit moved the next full sync point before the segment's end: no step may cross it
    // (stop_tick() is a multiple of every bin up to the largest step, so all land on it).
    while (stop_tick() < time::kTimelineEnd && bin > 1 &&
           ti_current_ + (IntTime(1) << bin) > stop_tick())
      --bin;
    particles_.ti_end_new[i] = ti_current_ + (IntTime(1) << bin);
  }
}

void Simulation::compute_hydro_forces() {
  wake_ups_ = 0;
  const auto active = active_gas();
  if (comm_.sum(static_cast<long long>(particles_.n_gas())) == 0) return;
  // The next sync point: a woken particle ends its step there (GIZMO's choice, numerics 5.5).
  const IntTime next = earliest_step_end(true);
  if constexpr (kMfm) {
    const auto st =
        hydro::mfm::compute_fluxes(comm_, box_, particles_, active, mfm_settings_, ti_current_,
                                   next, timeline_.tick_length(), mfm_counters_, mfm_lists_);
    timers_.add(kTreeBuild, st.tree_seconds);
    timers_.add(kHydro, st.loop_seconds);
    exchange_energy_error_ = st.exchange_energy_error;
    max_exchange_energy_error_ = std::max(max_exchange_energy_error_, exchange_energy_error_);
  } else {
    const auto st = hydro::sph::compute_forces(comm_, box_, particles_, active, sph_settings_,
                                               ti_current_, next, timeline_.tick_length());
    timers_.add(kTreeBuild, st.tree_seconds);
    timers_.add(kHydro, st.loop_seconds);
  }
  // Cut the flagged steps short; the pairs of this sync point saw the old ends.
  long long woken = 0;
  for (std::size_t j = 0; j < particles_.n_gas(); ++j) {
    if (particles_.wake_flag[j] && !is_active(j) && particles_.ti_end[j] > next) {
      particles_.ti_wake[j] = ti_current_;
      particles_.ti_end[j] = next;
      ++woken;
    }
    particles_.wake_flag[j] = 0;
  }
  wake_ups_ = comm_.sum(woken);
}

void Simulation::finish_step() {
  log::ScopedTimer t(timers_, kTimeline);
  const double gm1 = sph_settings_.gamma - 1;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (!is_active(i)) continue;
    if (i < particles_.n_gas()) {
      // The synchronised state: everything paid so far minus what was paid beyond now.
      for (int d = 0; d < 3; ++d)
        particles_.vel_pred[i][d] = particles_.vel[i][d] - particles_.prepaid_vel[i][d];
      if constexpr (kMfm) {
        // MFM books the prepaid part as total specific energy: u = e - e_prepaid - v_sync^2/2
        // with e = u_mid + v_mid^2/2, so the synchronised state holds exactly what was paid.
        double v2 = 0, w2 = 0;
        for (int d = 0; d < 3; ++d) {
          v2 += particles_.vel[i][d] * particles_.vel[i][d];
          w2 += particles_.vel_pred[i][d] * particles_.vel_pred[i][d];
        }
        particles_.thermal_pred[i] =
            particles_.thermal[i] + 0.5 * v2 - particles_.prepaid_thermal[i] - 0.5 * w2;
      } else {
        particles_.thermal_pred[i] = particles_.thermal[i] - particles_.prepaid_thermal[i];
      }
      particles_.u[i] = kMfm ? particles_.thermal_pred[i]
                             : particles_.thermal_pred[i] * std::pow(particles_.rho[i], gm1) / gm1;
    }
    particles_.time_bin[i] =
        static_cast<std::int8_t>(time::bin_of_step(particles_.ti_end_new[i] - ti_current_));
    particles_.ti_begin[i] = ti_current_;
    particles_.ti_end[i] = particles_.ti_end_new[i];
    particles_.ti_wake[i] = -1;
  }
  if (settings_.u_floor > 0) apply_energy_floor();
}

void Simulation::apply_energy_floor() {
  // MinEgySpec / MinGasTemp: the synchronised u of every particle that ended its step is held at
  // u_min; the prepaid part is unchanged, so the floor acts on the state the next step starts
  // from (GADGET-4 applies its floor in the kick in the same way). The floor adds energy on
  // purpose; it is counted and its energy reported, so that conservation checks can subtract it.
  const double gm1 = sph_settings_.gamma - 1, u_min = settings_.u_floor;
  double sums[2] = {0, 0};  // events, energy added
  for (std::size_t i = 0; i < particles_.n_gas(); ++i) {
    if (particles_.ti_begin[i] != ti_current_ || particles_.u[i] >= u_min) continue;
    const double du = u_min - particles_.u[i];
    // MFM evolves u itself; SPH the entropic function A = (gamma - 1) u / rho^(gamma - 1).
    const double d_thermal = kMfm ? du : du * gm1 / std::pow(particles_.rho[i], gm1);
    particles_.thermal[i] += d_thermal;
    particles_.thermal_pred[i] += d_thermal;
    particles_.u[i] = u_min;
    sums[0] += 1;
    sums[1] += particles_.mass[i] * du;
  }
  comm_.allreduce(sums, 2, mpi::Op::Sum);
  if (sums[0] == 0) return;
  floor_events_ += static_cast<long long>(sums[0]);
  floor_energy_ += sums[1];
  log::info("FLOOR: " + std::to_string(static_cast<long long>(sums[0])) +
            " particle(s) raised to u_min = " + log::format_g(u_min, 17) + ", energy added " +
            log::format_g(sums[1], 17) + " (run: " + std::to_string(floor_events_) +
            " events, energy " + log::format_g(floor_energy_, 17) + ")");
}

}  // namespace gadfly
