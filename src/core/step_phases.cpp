// The phases of one step of Simulation (called from run.cpp in this order).
#include <algorithm>
#include <cmath>

#include "gadfly/core/error.hpp"
#include "gadfly/core/simulation.hpp"
#include "gadfly/hydro/density.hpp"
#include "gadfly/log/logger.hpp"

namespace gadfly {

void Simulation::start_segment(double t_begin) {
  segment_begin_ = t_begin;
  segment_end_ = settings_.time_max;
  if (auto next = schedule_->next_after(t_begin); next && *next < segment_end_)
    segment_end_ = *next;
  timeline_ = time::Timeline(segment_begin_, segment_end_);
  ti_current_ = 0;
  for (auto& t : particles_.ti_begin) t = 0;
}

bool Simulation::at_segment_end() const {
  return ti_current_ == time::kTimelineEnd || timeline_.empty();
}

void Simulation::close_segment() {
  const double t = segment_end_;
  const auto k = schedule_->first_index_at_or_after(t);
  const bool output_due = k && schedule_->time_of(*k) == t && last_snapshot_time_ != t;
  // GADGET-2 convention: a last snapshot at TimeMax, unless one was just written there.
  const bool final_due = t >= settings_.time_max && last_snapshot_time_ != t;
  if (output_due || final_due) write_snapshot();
  if (t >= settings_.time_max) return;
  start_segment(t);
  assign_time_steps();  // all particles are synchronised and start a new step here
}

IntTime Simulation::find_next_sync_point() const {
  log::ScopedTimer t(const_cast<log::Timers&>(timers_), kTimeline);
  IntTime next = time::kTimelineEnd;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    next = std::min(next, particles_.ti_begin[i] + (IntTime(1) << particles_.time_bin[i]));
  return comm_.min(static_cast<long long>(next));
}

void Simulation::drift_to(IntTime ti) {
  log::ScopedTimer t(timers_, kDrift);
  const double t_old = current_time();
  const double t_new = ti == time::kTimelineEnd ? segment_end_ : timeline_.time_of(ti);
  const double dt = t_new - t_old;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    Vec3& x = particles_.pos[i];
    const Vec3& v = particles_.vel[i];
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
  ti_current_ = ti;
}

void Simulation::update_domain() {
  log::ScopedTimer t(timers_, kDomain);
  domain::BalanceReport r;
  const bool first = step_ == 0 && ti_current_ == 0 && segment_begin_ == settings_.time_begin &&
                     decomposition_.splits().empty();
  if (first || decomposition_.needs_rebalance(comm_, particles_))
    r = decomposition_.decompose(comm_, box_, particles_);
  else
    r = decomposition_.exchange_after_drift(comm_, particles_);
  logs_->domain(step_, current_time(), r.count_imbalance, r.cost_imbalance);
}

std::vector<std::size_t> Simulation::active_gas() const {
  std::vector<std::size_t> a;
  for (std::size_t i = 0; i < particles_.n_gas(); ++i)
    if (particles_.ti_begin[i] + (IntTime(1) << particles_.time_bin[i]) == ti_current_ ||
        ti_current_ == 0)
      a.push_back(i);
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
  const hydro::DensityStats st = hydro::compute_density(comm_, box_, particles_, active, opts);
  timers_.add(kTreeBuild, st.tree_seconds);
  timers_.add(kDensity, st.loop_seconds);
  if (st.at_limit > 0)
    log::warning("DENSITY: " + std::to_string(st.at_limit) + " particle(s) stopped at the "
                 "smoothing-length limit (MaxHsml or half the periodic box) with N != DesNumNgb");
  has_smoothing_lengths_ = true;
  for (std::size_t i = particles_.n_gas(); i < particles_.size(); ++i) particles_.cost[i] = 1;
}

void Simulation::assign_time_steps() {
  log::ScopedTimer t(timers_, kTimeline);
  if (ti_current_ == time::kTimelineEnd) return;  // steps start in the next segment
  // Only criterion without forces: MaxSizeTimestep (hydro CFL and gravity arrive with them).
  const double dt_wanted = settings_.max_size_timestep;
  const int wanted_bin = timeline_.bin_for_step(dt_wanted);
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const bool active =
        ti_current_ == 0 ||
        particles_.ti_begin[i] + (IntTime(1) << particles_.time_bin[i]) == ti_current_;
    if (!active) continue;
    if (settings_.min_size_timestep > 0 && dt_wanted < settings_.min_size_timestep)
      GADFLY_FATAL("particle ID " + std::to_string(particles_.id[i]) + " wants a step " +
                   std::to_string(dt_wanted) + " below MinSizeTimestep (criterion: "
                   "MaxSizeTimestep)");
    particles_.time_bin[i] = static_cast<std::int8_t>(time::Timeline::aligned_bin(ti_current_, wanted_bin));
    particles_.ti_begin[i] = ti_current_;
  }
}

void Simulation::log_step(IntTime ti_old) {
  log::ScopedTimer t(timers_, kLogs);
  log::StepInfo s;
  s.step = step_;
  s.time = current_time();
  s.dt = step_ == 0 ? 0.0 : s.time - last_log_time_;
  last_log_time_ = s.time;
  std::vector<long long> bins(time::kMaxBin + 1, 0);
  long long active = 0, active_gas_count = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    ++bins[particles_.time_bin[i]];
    if (particles_.ti_begin[i] == ti_current_ || ti_current_ == time::kTimelineEnd) {
      ++active;
      if (i < particles_.n_gas()) ++active_gas_count;
    }
  }
  comm_.allreduce(bins.data(), static_cast<int>(bins.size()), mpi::Op::Sum);
  s.active = comm_.sum(active);
  s.active_gas = comm_.sum(active_gas_count);
  s.lowest_bin = -1;
  for (int b = 0; b <= time::kMaxBin; ++b)
    if (bins[b]) {
      if (s.lowest_bin < 0) s.lowest_bin = b;
      s.highest_bin = b;
      ++s.occupied_bins;
    }
  const double now = log::wall_seconds();
  s.total_wall = now - wall_start_;
  s.step_wall = now - last_step_wall_;
  last_step_wall_ = now;
  const double span = settings_.time_max - settings_.time_begin;
  const double done = span > 0 ? (s.time - settings_.time_begin) / span : 1.0;
  s.remaining_wall = done > 0 ? s.total_wall * (1 - done) / done : 0.0;
  log::info(log::progress_line(s));
  logs_->info(s);
  timers_.stop();
  logs_->cpu(s, timers_, comm_.size());
  timers_.new_step();
  ++step_;
}

}  // namespace gadfly
