// Diagnostics of Simulation: the progress line, info.txt, timebins.txt, cpu.txt, energy.txt.
#include <cmath>
#include <cstdio>
#include <string>

#include "gadfly/core/simulation.hpp"
#include "gadfly/log/logger.hpp"

namespace gadfly {

void Simulation::log_step() {
  log::ScopedTimer t(timers_, kLogs);
  log::StepInfo s;
  s.step = step_;
  s.time = current_time();
  s.dt = step_ == 0 ? 0.0 : s.time - last_log_time_;
  last_log_time_ = s.time;
  s.wake_ups = wake_ups_;
  // Particles per bin (all, gas) and which bins have just started a step (were active).
  const std::size_t nb = time::kMaxBin + 1;
  std::vector<long long> counts(3 * nb, 0);
  long long active = 0, active_gas_count = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const std::size_t b = static_cast<std::size_t>(particles_.time_bin[i]);
    ++counts[b];
    if (i < particles_.n_gas()) ++counts[nb + b];
    if (particles_.ti_begin[i] == ti_current_) {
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
  const double span = settings_.time_max - settings_.time_begin;
  const double done = span > 0 ? (s.time - settings_.time_begin) / span : 1.0;
  s.remaining_wall = done > 0 ? s.total_wall * (1 - done) / done : 0.0;
  log::info(log::progress_line(s));
  logs_->info(s);
  logs_->timebins(s, all, gas, act, timeline_.tick_length());
  write_statistics();
  if constexpr (config::kHydro == config::HydroKind::MFM) report_mfm_counters(false);
  timers_.stop();
  logs_->cpu(s, timers_, comm_.size());
  timers_.new_step();
  ++step_;
}

void Simulation::write_statistics() {
  // Every TimeBetStatistics (entry k exactly at TimeBegin + k dt), and at every full sync.
  const double t = current_time();
  const double every = params_.get_double("TimeBetStatistics");
  const bool due = t >= settings_.time_begin + next_statistics_ * every;
  const bool all_synchronised = ti_current_ == 0 || ti_current_ == stop_tick();
  if (!due && !all_synchronised) return;
  while (t >= settings_.time_begin + next_statistics_ * every) ++next_statistics_;
  // Kinetic and thermal energy of the state at t (predicted for inactive particles); momentum
  // from the drift velocities, which every pair impulse changes antisymmetrically.
  const double gm1 = sph_settings_.gamma - 1;
  double sums[6] = {0, 0, 0, 0, 0, 0};  // e_kin, e_th, p_x, p_y, p_z, mass
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const bool gas = i < particles_.n_gas();
    const Vec3& v = gas ? particles_.vel_pred[i] : particles_.vel[i];
    const double m = particles_.mass[i];
    sums[0] += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (gas)
      sums[1] += config::kHydro == config::HydroKind::MFM
                     ? m * particles_.thermal_pred[i]
                     : m * particles_.thermal_pred[i] * std::pow(particles_.rho[i], gm1) / gm1;
    for (int d = 0; d < 3; ++d) sums[2 + d] += m * particles_.vel[i][d];
    sums[5] += m;
  }
  double totals[6];
  for (int k = 0; k < 6; ++k) totals[k] = comm_.ordered_sum(sums[k]);
  logs_->energy(t, totals[0], totals[1], {totals[2], totals[3], totals[4]}, totals[5]);
}

}  // namespace gadfly

namespace gadfly {

void Simulation::report_mfm_counters(bool final_report) {
  // Safeguards are never silent (numerics.md 4.9.5, 4.11): a line for every step in which one
  // fired, and the totals of the run at the end.
  if (!final_report) mfm_totals_.merge(mfm_counters_);
  const hydro::mfm::MfmCounters& c = final_report ? mfm_totals_ : mfm_counters_;
  const auto& ch = c.pair.chain;
  // The HLLC stages of the chain, the P* floor and the vacuum pre-check are routine (GIZMO's
  // default path); the later stages, retries and energy safeguards get a line in their step.
  const std::uint64_t serious = ch.pvrs_bad + ch.exact_bad + ch.first_order_retry +
                                ch.zero_velocity_retry + ch.failures + c.pair.primary_fallbacks +
                                c.dual_energy + c.u_floor + c.singular;
  char buf[768];
  std::snprintf(
      buf, sizeof buf,
      "MFM%s: pairs %llu, SPH-like faces %llu, first-order faces %llu, adiabatic faces "
      "%llu, regularised matrices %llu, singular %llu; Riemann: solver fall-backs "
      "%llu, HLLC(a) bad %llu, HLLC(b) bad %llu, PVRS bad %llu, exact bad %llu, "
      "vacuum pre-check %llu, P* floor %llu, first-order retries %llu, zero-velocity "
      "retries %llu; dual-energy %llu, u floor %llu, energy returned by neighbours %llu, "
      "energy return capped %llu; %s energy error of the flux "
      "exchange %.3e",
      final_report ? " totals" : (" step " + std::to_string(step_)).c_str(),
      (unsigned long long)c.pair.pairs, (unsigned long long)c.pair.sph_faces,
      (unsigned long long)c.pair.first_order_faces, (unsigned long long)c.pair.adiabatic_faces,
      (unsigned long long)c.regularised, (unsigned long long)c.singular,
      (unsigned long long)c.pair.primary_fallbacks, (unsigned long long)ch.hllc_simple_bad,
      (unsigned long long)ch.hllc_einfeldt_bad, (unsigned long long)ch.pvrs_bad,
      (unsigned long long)ch.exact_bad, (unsigned long long)ch.vacuum_precheck,
      (unsigned long long)ch.pressure_floor, (unsigned long long)ch.first_order_retry,
      (unsigned long long)ch.zero_velocity_retry, (unsigned long long)c.dual_energy,
      (unsigned long long)c.u_floor, (unsigned long long)c.energy_returned,
      (unsigned long long)c.energy_unreturned, final_report ? "largest relative" : "relative",
      final_report ? max_exchange_energy_error_ : exchange_energy_error_);
  if (final_report || serious > 0) log::info(buf);
  if (!final_report) mfm_counters_ = hydro::mfm::MfmCounters{};
}

}  // namespace gadfly
