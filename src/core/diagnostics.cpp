// Diagnostics of Simulation: the progress line, info.txt, timebins.txt, cpu.txt, energy.txt.
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "gadfly/core/simulation.hpp"
#include "gadfly/log/logger.hpp"

namespace gadfly {

void Simulation::log_step() {
  log::ScopedTimer t(timers_, kLogs);
  log::StepInfo s;
  s.step = run_.step;
  s.time = current_time();
  s.comoving = settings_.comoving;
  // The system step: in time, or in ln a for a comoving run.
  s.dt = run_.step == 0
             ? 0.0
             : (s.comoving ? std::log(s.time / run_.last_log_time) : s.time - run_.last_log_time);
  run_.last_log_time = s.time;
  s.wake_ups = run_.wake_ups;
  // Particles per bin (all, gas) and which bins have just started a step (were active).
  const std::size_t nb = time::kMaxBin + 1;
  std::vector<long long> counts(3 * nb, 0);
  long long active = 0, active_gas_count = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const std::size_t b = static_cast<std::size_t>(particles_.time_bin[i]);
    ++counts[b];
    if (i < particles_.n_gas()) ++counts[nb + b];
    if (particles_.ti_begin[i] == run_.ti_current) {
      ++counts[2 * nb + b];
      ++active;
      if (i < particles_.n_gas()) ++active_gas_count;
    }
  }
  comm_.allreduce(counts.data(), static_cast<int>(counts.size()), mpi::Op::Sum);
  std::vector<long long> all(counts.begin(), counts.begin() + nb),
      gas(counts.begin() + nb, counts.begin() + 2 * nb), act(counts.begin() + 2 * nb, counts.end());
  s.active = comm_.sum(active);
  s.active_gas = comm_.sum(active_gas_count);
  s.lowest_bin = -1;
  for (std::size_t b = 0; b < nb; ++b)
    if (all[b]) {
      if (s.lowest_bin < 0) s.lowest_bin = static_cast<int>(b);
      s.highest_bin = static_cast<int>(b);
      ++s.occupied_bins;
    }
  const double now = log::wall_seconds();
  s.total_wall = now - wall_start_;
  s.step_wall = now - last_step_wall_;
  last_step_wall_ = now;
  // The fraction of the run done: of the time, or of ln a in comoving runs (its timeline). The
  // first step's round-off (a from ln a) is no progress.
  const double span = settings_.comoving ? std::log(settings_.time_max / settings_.time_begin)
                                         : settings_.time_max - settings_.time_begin;
  const double elapsed =
      settings_.comoving ? std::log(s.time / settings_.time_begin) : s.time - settings_.time_begin;
  const double done = span > 0 ? elapsed / span : 1.0;
  s.remaining_wall = done > 1e-12 ? s.total_wall * (1 - done) / done : 0.0;
  log::info(log::progress_line(s));
  logs_->info(s);
  logs_->timebins(s, all, gas, act, timeline_.tick_length());
  write_statistics();
  scheme_.report_step(run_.step);
  entropy_switch_.report_step(comm_, run_.step);
  timers_.stop();
  logs_->cpu(s, timers_, comm_.size());
  timers_.new_step();
  ++run_.step;
}

void Simulation::write_statistics() {
  // Every TimeBetStatistics (entry k exactly at TimeBegin + k dt), and at every full sync.
  const double t = current_time();
  const double every = params_.get_double("TimeBetStatistics");
  // Comoving: entry k at TimeBegin every^k (GADGET: a factor, as for the snapshots).
  auto entry = [&](long long k) {
    return settings_.comoving ? settings_.time_begin * std::pow(every, double(k))
                              : settings_.time_begin + double(k) * every;
  };
  const bool due = t >= entry(run_.next_statistics);
  const bool all_synchronised = run_.ti_current == 0 || run_.ti_current == time::kTimelineEnd;
  if (!due && !all_synchronised) return;
  while (t >= entry(run_.next_statistics)) ++run_.next_statistics;
  // Kinetic and thermal energy of the state at t (predicted for inactive particles); momentum
  // from the drift velocities, which every pair impulse changes antisymmetrically.
  using hydro::Scheme;
  // Between full sync points the stored potentials are those of each particle's last force
  // computation; W then needs the potential of the current positions (GADGET-2 computes it
  // for the statistics in the same way).
  bool stale = false;  // some particle's last force lies before now
  for (std::size_t i = 0; i < particles_.size() && settings_.self_gravity; ++i)
    stale = stale || particles_.ti_begin[i] != run_.ti_current;
  const std::vector<double> phi =
      settings_.self_gravity && comm_.any(stale) ? current_potential() : particles_.potential;
  // Per type: kinetic, thermal, potential; then momentum and mass.
  constexpr int kPerType = 3;
  using Sums = std::array<double, kPerType * kNumTypes + 4>;
  Sums sums{};
  // Comoving: the peculiar velocity w / a and the physical potential phi_c / a (numerics.md
  // 7.1), as GADGET's energy.txt.
  const double kin_factor = settings_.comoving ? 1.0 / (t * t) : 1.0;
  const double pot_factor = settings_.comoving ? 1.0 / t : 1.0;
  const double rho_factor = settings_.comoving ? 1.0 / (t * t * t) : 1.0;  // rho_c -> rho
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    double* ty = &sums[kPerType * static_cast<std::size_t>(particles_.type[i])];
    const Vec3& v = particles_.vel_pred[i];
    const double m = particles_.mass[i];
    ty[0] += 0.5 * m * kin_factor * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (i < particles_.n_gas())
      ty[1] += m * scheme_.eos().u_of<Scheme::kThermal>(particles_.rho[i] * rho_factor,
                                                        particles_.thermal_pred[i]);
    // W = 1/2 sum m phi for self-gravity, sum m phi for the static external field.
    if (settings_.self_gravity) ty[2] += 0.5 * m * pot_factor * phi[i];
    if (settings_.external.active()) {  // the static field at the current position
      Vec3 unused{0, 0, 0};
      ty[2] += m * settings_.external.add(particles_.pos[i], unused);
    }
    for (int d = 0; d < 3; ++d) sums[kPerType * kNumTypes + d] += m * particles_.vel[i][d];
    sums[kPerType * kNumTypes + 3] += m;
  }
  // Deterministic: every rank's sums added in rank order.
  Sums totals{};
  for (const Sums& r : comm_.allgather(sums))
    for (std::size_t k = 0; k < totals.size(); ++k) totals[k] += r[k];
  log::EnergyTotals e;
  e.time = t;
  for (int ty = 0; ty < kNumTypes; ++ty) {
    e.kinetic[ty] = totals[kPerType * ty];
    e.thermal[ty] = totals[kPerType * ty + 1];
    e.potential[ty] = totals[kPerType * ty + 2];
  }
  e.momentum = {totals[kPerType * kNumTypes], totals[kPerType * kNumTypes + 1],
                totals[kPerType * kNumTypes + 2]};
  e.mass = totals[kPerType * kNumTypes + 3];
  logs_->energy(e);
  if (settings_.gravity_on()) {
    double k = 0, u = 0, w = 0;
    for (int ty = 0; ty < kNumTypes; ++ty)
      k += e.kinetic[ty], u += e.thermal[ty], w += e.potential[ty];
    log::info("ENERGY: t=" + log::format_g(t, 8) + " E=" + log::format_g(k + u + w, 10) + " K=" +
              log::format_g(k, 8) + " U=" + log::format_g(u, 8) + " W=" + log::format_g(w, 8));
  }
}

}  // namespace gadfly

namespace gadfly {}  // namespace gadfly
