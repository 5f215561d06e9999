// The phases of one step of Simulation (called from run.cpp in this order).
#include <algorithm>
#include <cmath>

#include "gadfly/base/error.hpp"
#include "gadfly/core/simulation.hpp"
#include "gadfly/hydro/density.hpp"
#include "gadfly/log/logger.hpp"
#include "gadfly/tree/geometry.hpp"

namespace gadfly {
using hydro::Scheme;

void Simulation::start_segment(double t_begin) {
  run_.segment_begin = t_begin;
  run_.segment_end = settings_.time_max;
  if (auto next = schedule_->next_after(t_begin); next && *next < run_.segment_end)
    run_.segment_end = *next;
  timeline_ = time::Timeline(run_.segment_begin, run_.segment_end, settings_.comoving);
  run_.ti_current = 0;
  // Every particle starts a zero-length step (bin 0) at the segment's first tick, so all are
  // active there and no pair has anything prepaid (numerics.md 5.2, 5.4).
  std::fill(particles_.ti_begin.begin(), particles_.ti_begin.end(), 0);
  std::fill(particles_.ti_end.begin(), particles_.ti_end.end(), 0);
  std::fill(particles_.ti_wake.begin(), particles_.ti_wake.end(), -1);
  std::fill(particles_.time_bin.begin(), particles_.time_bin.end(), 0);
  run_.pm_ti_begin = run_.pm_ti_end = run_.pm_ti_paid =
      0;  // TreePM: a PM step ends (and begins) here
}

bool Simulation::at_segment_end() const {
  return run_.ti_current == time::kTimelineEnd || timeline_.empty();
}

void Simulation::close_segment() {
  const double t = run_.segment_end;
  const auto k = schedule_->first_index_at_or_after(t);
  const bool output_due = k && schedule_->time_of(*k) == t;
  // GADGET-2 convention: a last snapshot at TimeMax, unless one was just written there.
  const bool final_due = t >= settings_.time_max;
  if ((output_due || final_due) && run_.last_snapshot_time != t) write_snapshot();
  if (t >= settings_.time_max) return;
  start_segment(t);
  compute_density();
  // Every particle is active here: the rule of update_domain (not called at a segment end)
  // gets a new tree too, built from the store as it is (no exchange needed).
  if (!keep_gravity_tree()) grav_tree_.clear();
  compute_gravity(false);
  assign_time_steps();
  compute_hydro_forces();
  kick();
  hold_frozen();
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
  const double t_new = ti == time::kTimelineEnd ? run_.segment_end : timeline_.time_of(ti);
  const double dt = t_new - t_old;
  // Comoving (numerics.md 7.2): dx = w D(a_old, a_new), and the predicted velocity of an
  // inactive particle gains g_c K_g; otherwise both factors are dt.
  // The gas's rates are per unit physical time: int dt over the interval (numerics.md 7.2).
  const double dt_drift = cosmo_ ? cosmo_->drift(t_old, t_new) : dt;
  const double dt_kick = cosmo_ ? cosmo_->kick_gravity(t_old, t_new) : dt;
  const double dt_hydro = cosmo_ ? cosmo_->time(t_old, t_new) : dt;
  // TreePM: the synchronised velocities gain the long-range force too; a scheme that drifts
  // with them adds the PM kick paid beyond now, as the drift velocity `vel` holds it.
  const bool with_pm = particles_.with_pm;
  const double pm_ahead = with_pm ? gravity_kick_factor(run_.ti_current, run_.pm_ti_paid) : 0.0;
  const std::size_t n_gas = particles_.n_gas();
  // Each particle on its own: on threads (base/threads.hpp), the same result for any count.
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    Vec3& x = particles_.pos[i];
    const Vec3 v = i < n_gas ? scheme_.drift_velocity(particles_, i, dt_hydro, dt_kick, pm_ahead)
                             : particles_.vel[i];
    for (int d = 0; d < kDim; ++d) {
      x[d] += v[d] * dt_drift;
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
  // Comoving: d rho_c / dt = -rho_c div_x w / a^2, so div v times the drift factor; the store's
  // pressure P_c = a^3 P(rho_c / a^3) at the new a (numerics.md 7.1, 7.3).
  const double h_cap = tree::max_search_radius<kDim>(box_);
  const hydro::IdealGas& eos = scheme_.eos();
  // A u-based thermal variable also cools adiabatically with the expansion, by the exact factor
  // (a_old / a_new)^(3 (gamma - 1)) (numerics.md 7.4); the entropic function does not change.
  const double a3 = cosmo_ ? t_new * t_new * t_new : 1.0, ia3 = 1 / a3;
  const double hubble_cooling = cosmo_ && Scheme::kThermal == hydro::ThermalVariable::InternalEnergy
                                    ? std::pow(t_old / t_new, 3 * (eos.gamma - 1))
                                    : 1.0;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < particles_.n_gas(); ++i) {
    for (int d = 0; d < 3; ++d)
      particles_.vel_pred[i][d] +=
          particles_.acc_hydro[i][d] * dt_hydro + particles_.acc_grav[i][d] * dt_kick;
    if (with_pm)
      for (int d = 0; d < 3; ++d) particles_.vel_pred[i][d] += particles_.acc_pm[i][d] * dt_kick;
    particles_.thermal_pred[i] =
        std::max(0.5 * particles_.thermal_pred[i],
                 particles_.thermal_pred[i] + particles_.dthermal_dt[i] * dt_hydro) *
        hubble_cooling;
    const double phi = std::clamp(particles_.div_v[i] * dt_drift, -0.3, 0.3);
    particles_.rho[i] *= std::exp(-phi);
    particles_.hsml[i] = std::min(particles_.hsml[i] * std::exp(phi / kDim), h_cap);
    particles_.pressure[i] =
        a3 * eos.pressure<Scheme::kThermal>(particles_.rho[i] * ia3, particles_.thermal_pred[i]);
    particles_.sound_speed[i] = eos.sound_speed(particles_.rho[i], particles_.pressure[i]);
  }
  if (settings_.gravity_on())  // collisionless particles: predicted from their last |a|
    for (std::size_t i = particles_.n_gas(); i < particles_.size(); ++i)
      for (int d = 0; d < 3; ++d)
        particles_.vel_pred[i][d] +=
            (particles_.acc_grav[i][d] + (with_pm ? particles_.acc_pm[i][d] : 0.0)) * dt_kick;
  run_.ti_current = ti;
}

void Simulation::update_domain() {
  log::ScopedTimer t(timers_, kDomain);
  domain::BalanceReport r;
  // GADGET-2: between rebuilds of the gravity tree the particles stay on their ranks (the hydro
  // loops find them by the ranks' actual extents) and keep their order, which the tree needs.
  if (keep_gravity_tree()) {
    r = decomposition_.balance(comm_, particles_);
    logs_->domain(run_.step, current_time(), r.count_imbalance, r.cost_imbalance);
    return;
  }
  grav_tree_.clear();  // the exchange re-sorts the store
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
      log::info("DOMAIN: new decomposition at step " + std::to_string(run_.step) +
                " (max/mean cost " + std::to_string(r.cost_imbalance) + " after it)");
  } else
    r = decomposition_.exchange_after_drift(comm_, particles_);
  logs_->domain(run_.step, current_time(), r.count_imbalance, r.cost_imbalance);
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
  opts.guess_hsml = !run_.has_smoothing_lengths;
  scheme_.density_options(opts);
  if (!run_.gas_initialised) {  // sound speeds from u for the first signal speeds
    particles_.vel_pred = particles_.vel;
    for (std::size_t i = 0; i < particles_.n_gas(); ++i)
      particles_.sound_speed[i] = scheme_.eos().sound_speed_from_u(particles_.u[i]);
  }
  for (std::size_t i : active) particles_.div_v_prev[i] = particles_.div_v[i];
  const hydro::DensityStats st = hydro::compute_density(comm_, box_, particles_, active, opts);
  timers_.add(kTreeBuild, st.tree_seconds);
  timers_.add(kDensity, st.loop_seconds);
  if (st.at_limit > 0)
    log::warning("DENSITY: " + std::to_string(st.at_limit) +
                 " particle(s) stopped at the "
                 "smoothing-length limit (MaxHsml or half the periodic box) with N != DesNumNgb");
  run_.has_smoothing_lengths = true;
  log::ScopedTimer t(timers_, kHydro);
  const bool first_call = !run_.gas_initialised;
  if (first_call) {
    scheme_.init_gas(particles_, active, expansion());
    run_.gas_initialised = true;
  }
  const hydro::LoopTimes lt = scheme_.after_density(comm_, box_, particles_, active,
                                                    sync_point(run_.ti_current), first_call);
  timers_.add(kTreeBuild, lt.tree_seconds);
  for (std::size_t i = particles_.n_gas(); i < particles_.size(); ++i) particles_.cost[i] = 1;
}

void Simulation::assign_time_steps() {
  log::ScopedTimer t(timers_, kTimeline);
  const bool segment_end = run_.ti_current == time::kTimelineEnd;
  const hydro::WakeUpSettings& wake = scheme_.wake();
  const bool limiter = wake.wake_factor > 0;
  // TreePM: a new PM step where one ends; no particle step is longer, so every PM step ends at
  // a tick where all particles are synchronised (GADGET-2's PM_Ti_endstep, numerics.md 6.3).
  if (pm_due()) {
    run_.pm_ti_begin = run_.ti_current;
    run_.pm_ti_end = run_.ti_current + pm_step_ticks();
  }
  const int pm_bin = pm_ ? time::bin_of_step(run_.pm_ti_end - run_.pm_ti_begin) : 64;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (!is_active(i)) continue;
    if (segment_end) {  // no new step in this segment: the pairs pay their arrears only
      particles_.ti_end_new[i] = run_.ti_current;
      continue;
    }
    double dt = settings_.max_size_timestep;
    const char* criterion = "MaxSizeTimestep";
    const bool gas = i < particles_.n_gas();
    if (gas) {
      hydro::CflStep cfl = scheme_.cfl_step(particles_, i);
      // Comoving (numerics.md 7.5): the physical length a dx, the step in ln a = H dt.
      if (cosmo_) cfl.dt *= current_time() * cosmo_->hubble(current_time());
      if (cfl.dt < dt) {
        dt = cfl.dt;
        criterion = cfl.criterion;
      }
    }
    if (settings_.gravity_on()) {
      // dt = sqrt(2 eta eps / |a|), eps Plummer-equivalent; gas: min(eps, H / 2) (numerics.md
      // 5.1), |a| the total acceleration. Comoving (7.5): in physical time, eps_phys = a eps,
      // |a_phys| = |g_c| / a^2, converted to a step in ln a by H(a).
      double eps = softening_of(i);
      if (gas) eps = std::min(eps, 0.5 * particles_.hsml[i]);
      double a = total_acceleration(i);
      double to_tau = 1;
      if (cosmo_) {
        const double sf = current_time();
        eps *= sf;
        a /= sf * sf;
        to_tau = cosmo_->hubble(sf);
      }
      if (a > 0 && eps > 0) {
        const double dt_grav = to_tau * std::sqrt(2 * settings_.grav_eta * eps / a);
        if (dt_grav < dt) {
          dt = dt_grav;
          criterion = "gravity (sqrt(2 ErrTolIntAccuracy eps / |a|))";
        }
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
      bin = std::min(bin, particles_.min_ngb_bin[i] + wake.max_bin_delta);
    bin = time::Timeline::aligned_bin(run_.ti_current, std::max(std::min(bin, pm_bin), 1));
    particles_.ti_end_new[i] = run_.ti_current + (IntTime(1) << bin);
  }
}

void Simulation::compute_hydro_forces() {
  run_.wake_ups = 0;
  // What an active particle paid beyond now belongs to its last step: every force of this sync
  // point prepays its new step afresh (mode C, numerics.md 5.4), for every type.
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (is_active(i)) particles_.prepaid_vel[i] = {0, 0, 0};
  const auto active = active_gas();
  if (comm_.sum(static_cast<long long>(particles_.n_gas())) == 0) return;
  // The next sync point: a woken particle ends its step there (GIZMO's choice, numerics 5.5).
  const IntTime next = earliest_step_end(true);
  hydro::SyncPoint sp = sync_point(run_.ti_current);
  sp.next_sync = next;
  const hydro::LoopTimes lt = scheme_.compute_forces(comm_, box_, particles_, active, sp);
  timers_.add(kTreeBuild, lt.tree_seconds);
  timers_.add(kHydro, lt.loop_seconds);
  // Cut the flagged steps short; the pairs of this sync point saw the old ends.
  long long woken = 0;
  for (std::size_t j = 0; j < particles_.n_gas(); ++j) {
    if (particles_.wake_flag[j] && !is_active(j) && particles_.ti_end[j] > next) {
      particles_.ti_wake[j] = run_.ti_current;
      particles_.ti_end[j] = next;
      ++woken;
    }
    particles_.wake_flag[j] = 0;
  }
  run_.wake_ups = comm_.sum(woken);
}

void Simulation::hold_frozen() {
  // Frozen particles keep zero velocity: what the forces of this sync point gave them is
  // absorbed (a wall), and its kinetic energy is counted so that conservation checks can add it.
  if (!settings_.any_frozen()) return;
  double absorbed = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (!is_frozen(i)) continue;
    const Vec3& v = particles_.vel[i];
    absorbed += 0.5 * particles_.mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    particles_.vel[i] = particles_.vel_pred[i] = particles_.prepaid_vel[i] = {0, 0, 0};
    particles_.acc_grav[i] = {0, 0, 0};
    if (particles_.with_pm) particles_.acc_pm[i] = {0, 0, 0};
    if (i < particles_.n_gas()) particles_.acc_hydro[i] = {0, 0, 0};
  }
  run_.frozen_work += comm_.ordered_sum(absorbed);
}

void Simulation::finish_step() {
  log::ScopedTimer t(timers_, kTimeline);
  const double a = scale_factor();
  double sync_floor[2] = {0, 0};  // comoving MFM guard below: events, energy added
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (!is_active(i)) continue;
    // The synchronised state: everything paid so far minus what was paid beyond now.
    for (int d = 0; d < 3; ++d)
      particles_.vel_pred[i][d] = particles_.vel[i][d] - particles_.prepaid_vel[i][d];
    if (i < particles_.n_gas()) {
      const double u_old = particles_.u[i];  // synchronised when the step began
      scheme_.synchronise(particles_, i, a);
      if (entropy_switch_.on())
        set_synchronised_u(i, entropy_switch_.apply(particles_, i, u_old, particles_.u[i], a));
      // Comoving: MFM books a prepaid impulse's kinetic energy with the peculiar velocity of the
      // a it was paid at, and takes it back at the a of the synchronisation; in cold gas whose
      // kinetic energy dwarfs u that mismatch (2 d ln a v . dv) can exceed u. GIZMO's rule
      // holds u at no less than half its value at the step's start; counted and logged.
      if (cosmo_ && particles_.u[i] < 0.5 * u_old) {
        sync_floor[0] += 1;
        sync_floor[1] += particles_.mass[i] * (0.5 * u_old - particles_.u[i]);
        set_synchronised_u(i, 0.5 * u_old);
      }
    }
    if (particles_.with_pm) {  // less the long-range kick paid beyond now (kick())
      const double ahead = gravity_kick_factor(run_.ti_current, run_.pm_ti_paid);
      for (int d = 0; d < 3; ++d) particles_.vel_pred[i][d] -= particles_.acc_pm[i][d] * ahead;
    }
    particles_.time_bin[i] =
        static_cast<std::int8_t>(time::bin_of_step(particles_.ti_end_new[i] - run_.ti_current));
    particles_.ti_begin[i] = run_.ti_current;
    particles_.ti_end[i] = particles_.ti_end_new[i];
    particles_.ti_wake[i] = -1;
  }
  if (cosmo_ && particles_.n_gas() > 0) {
    comm_.allreduce(sync_floor, 2, mpi::Op::Sum);
    if (sync_floor[0] > 0)
      log::info("SYNC FLOOR: " + std::to_string(static_cast<long long>(sync_floor[0])) +
                " particle(s) held at half their u of the step's start, energy added " +
                log::format_g(sync_floor[1], 10));
  }
  if (settings_.u_floor > 0) apply_energy_floor();
}

void Simulation::set_synchronised_u(std::size_t i, double u) {
  // MFM evolves u itself; SPH the entropic function A = (gamma - 1) u / rho^(gamma - 1), of the
  // physical density.
  const double a = scale_factor();
  const double d_thermal = scheme_.eos().thermal_change_of_du<hydro::Scheme::kThermal>(
      particles_.rho[i] / (a * a * a), u - particles_.u[i]);
  particles_.thermal[i] += d_thermal;
  particles_.thermal_pred[i] += d_thermal;
  particles_.u[i] = u;
}

void Simulation::apply_energy_floor() {
  // MinEgySpec / MinGasTemp: the synchronised u of every particle that ended its step is held at
  // u_min; the prepaid part is unchanged, so the floor acts on the state the next step starts
  // from (GADGET-4 applies its floor in the kick in the same way). The floor adds energy on
  // purpose; it is counted and its energy reported, so that conservation checks can subtract it.
  const double u_min = settings_.u_floor;
  double sums[2] = {0, 0};  // events, energy added
  for (std::size_t i = 0; i < particles_.n_gas(); ++i) {
    if (particles_.ti_begin[i] != run_.ti_current || particles_.u[i] >= u_min) continue;
    const double du = u_min - particles_.u[i];
    set_synchronised_u(i, u_min);
    sums[0] += 1;
    sums[1] += particles_.mass[i] * du;
  }
  comm_.allreduce(sums, 2, mpi::Op::Sum);
  if (sums[0] == 0) return;
  run_.floor_events += static_cast<long long>(sums[0]);
  run_.floor_energy += sums[1];
  log::info("FLOOR: " + std::to_string(static_cast<long long>(sums[0])) +
            " particle(s) raised to u_min = " + log::format_g(u_min, 17) + ", energy added " +
            log::format_g(sums[1], 17) + " (run: " + std::to_string(run_.floor_events) +
            " events, energy " + log::format_g(run_.floor_energy, 17) + ")");
}

}  // namespace gadfly
