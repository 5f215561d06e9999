// The MFM scheme's hooks for the run (scheme_hooks.hpp).
#include "gadfly/hydro/mfm/mfm_hooks.hpp"

#include <algorithm>
#include <cstdio>

#include "gadfly/build_config.hpp"
#include "gadfly/log/logger.hpp"

namespace gadfly::hydro::mfm {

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
      final_report ? max_exchange_energy_error_ : exchange_energy_error_);
  if (final_report || serious > 0) log::info(buf);
  if (!final_report) counters_ = hydro::mfm::MfmCounters{};
}

}  // namespace gadfly::hydro::mfm
