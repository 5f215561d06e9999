// The MFM scheme's hooks for the run (scheme_hooks.hpp).
#include "gadfly/hydro/mfm/mfm_hooks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "gadfly/build_config.hpp"
#include "gadfly/log/logger.hpp"

namespace gadfly::hydro::mfm {

namespace {
// The entropy switch's part of the MFM line (only where it is on).
std::string switch_note(const MfmCounters& c) {
  if (c.entropy_switch == 0) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf, "; entropy switch %llu step(s), energy changed by %.6e",
                (unsigned long long)c.entropy_switch, c.entropy_switch_energy);
  return buf;
}
}  // namespace

MfmScheme::MfmScheme(const params::ParameterSet& p)
    : settings_(read_mfm_settings(p)),
      eos_{settings_.pair.gamma},
      courant_fac_(p.get_double("CourantFac")) {}

std::string MfmScheme::description() const {
  return std::string(config::kHydroName) + " (Riemann " + std::string(config::kRiemannName) +
         ", limiters " + std::string(config::kLimiterName) + ")";
}

LoopTimes MfmScheme::after_density(const mpi::Communicator& comm, const Box& box,
                                   particles::ParticleStore& p,
                                   const std::vector<std::size_t>& active, const SyncPoint& sp,
                                   bool) {
  update_pressure(p, active, settings_.pair.gamma);
  const MfmStats st = compute_gradients(comm, box, p, active, settings_, sp.now, counters_, lists_);
  return {st.tree_seconds, 0.0};
}

LoopTimes MfmScheme::compute_forces(const mpi::Communicator& comm, const Box& box,
                                    particles::ParticleStore& p,
                                    const std::vector<std::size_t>& active, const SyncPoint& sp) {
  const MfmStats st = compute_fluxes(comm, box, p, active, settings_, sp, counters_, lists_);
  exchange_energy_error_ = st.exchange_energy_error;
  max_exchange_energy_error_ = std::max(max_exchange_energy_error_, exchange_energy_error_);
  return {st.tree_seconds, st.loop_seconds};
}

double MfmScheme::entropy_switch(particles::ParticleStore& p, std::size_t i, double u_new) {
  // GIZMO's particle-level energy-entropy switch (numerics.md 4.11, ENERGY_ENTROPY_SWITCH_IS_
  // ACTIVE): where the gravitational energy across a particle, e_pot = m |g| dx, dwarfs its
  // thermal energy, 0.01 e_pot > m max(u_old / 2, u_new), the energy equation's u is replaced by
  // the adiabatic change over the step. GIZMO integrates du/dt = -(P / rho) div v; the MFM
  // density obeys d rho / dt = -rho div v with the same div v, so u_old (rho / rho_old)^(gamma-1)
  // is that equation's exact solution over the step. The threshold is GIZMO's. Cold collapse:
  // noise velocities far above c_s shock-heat a gas whose u is negligible (numerics.md 8.11).
  constexpr double kSwitchCoefficient = 0.01;
  const double gm1 = eos_.gamma - 1;
  const double u_old = p.u[i], rho_old = p.rho_sync[i];
  double u = u_new;
  if (rho_old > 0 && p.rho[i] > 0) {  // not on the first closing (no step behind it)
    const Vec3& g = p.acc_grav[i];
    const double dx = std::pow(p.mass[i] / p.rho[i], 1.0 / kDim);
    const double e_pot = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]) * dx;
    if (kSwitchCoefficient * e_pot > std::max(0.5 * u_old, u_new)) {
      u = u_old * std::pow(p.rho[i] / rho_old, gm1);
      p.thermal[i] += u - u_new;  // the prepaid part is kept, as by the energy floor
      ++switch_local_.entropy_switch;
      switch_local_.entropy_switch_energy += p.mass[i] * (u - u_new);
    }
  }
  p.rho_sync[i] = p.rho[i];
  return u;
}

void MfmScheme::report_step(const mpi::Communicator& comm, long long step) {
  if (settings_.entropy_switch) {
    counters_.entropy_switch =
        static_cast<std::uint64_t>(comm.sum(static_cast<long long>(switch_local_.entropy_switch)));
    counters_.entropy_switch_energy = comm.ordered_sum(switch_local_.entropy_switch_energy);
    switch_local_ = MfmCounters{};
  }
  report(false, step);
}

void MfmScheme::report(bool final_report, long long step) {
  // Safeguards are never silent (numerics.md 4.9.5, 4.11): a line for every step in which one
  // fired, and the totals of the run at the end.
  if (!final_report) totals_.merge(counters_);
  const MfmCounters& c = final_report ? totals_ : counters_;
  const auto& ch = c.pair.chain;
  // The HLLC stages of the chain, the P* floor and the vacuum pre-check are routine (GIZMO's
  // default path); the later stages, retries and energy safeguards get a line in their step.
  const std::uint64_t serious = ch.pvrs_bad + ch.exact_bad + ch.first_order_retry +
                                ch.zero_velocity_retry + ch.failures + c.pair.primary_fallbacks +
                                c.dual_energy + c.u_floor + c.singular + c.entropy_switch;
  char buf[1024];
  std::snprintf(
      buf, sizeof buf,
      "MFM%s: pairs %llu, SPH-like faces %llu, first-order faces %llu, adiabatic faces "
      "%llu, regularised matrices %llu, singular %llu; Riemann: solver fall-backs "
      "%llu, HLLC(a) bad %llu, HLLC(b) bad %llu, PVRS bad %llu, exact bad %llu, "
      "vacuum pre-check %llu, P* floor %llu, first-order retries %llu, zero-velocity "
      "retries %llu; dual-energy %llu, u floor %llu, energy returned by neighbours %llu, "
      "energy return capped %llu; %s energy error of the flux "
      "exchange %.3e%s",
      final_report ? " totals" : (" step " + std::to_string(step)).c_str(),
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
      final_report ? max_exchange_energy_error_ : exchange_energy_error_, switch_note(c).c_str());
  if (final_report || serious > 0) log::info(buf);
  if (!final_report) counters_ = hydro::mfm::MfmCounters{};
}

}  // namespace gadfly::hydro::mfm
