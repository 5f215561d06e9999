// The SPH scheme's hooks for the run (scheme_hooks.hpp).
#include "gadfly/hydro/sph/sph_hooks.hpp"

#include "gadfly/build_config.hpp"

namespace gadfly::hydro::sph {

SphScheme::SphScheme(const params::ParameterSet& p)
    : settings_(read_sph_settings(p)),
      eos_{settings_.gamma},
      courant_fac_(p.get_double("CourantFac")) {}

std::string SphScheme::description() const {
  return std::string(config::kHydroName);
}

void SphScheme::init_gas(particles::ParticleStore& p, const std::vector<std::size_t>& gas,
                         const Expansion& e) const {
  init_entropy(p, gas, settings_.gamma, e);
  for (std::size_t i : gas)
    p.alpha[i] = settings_.viscosity_switch == 2 ? settings_.alpha_min : settings_.alpha_visc;
}

LoopTimes SphScheme::after_density(const mpi::Communicator&, const Box&,
                                   particles::ParticleStore& p,
                                   const std::vector<std::size_t>& active, const SyncPoint& sp,
                                   bool first_call) const {
  if (first_call) return {};
  update_pressure(p, active, settings_.gamma, sp.cosmo);
  if (settings_.viscosity_switch == 2) {
    std::vector<double> dt(active.size());
    for (std::size_t k = 0; k < active.size(); ++k)
      dt[k] = (sp.now - p.ti_begin[active[k]]) * sp.tick;
    update_viscosity_alpha(p, active, dt, settings_, sp.cosmo);
  }
  return {};
}

LoopTimes SphScheme::compute_forces(const mpi::Communicator& comm, const Box& box,
                                    particles::ParticleStore& p,
                                    const std::vector<std::size_t>& active,
                                    const SyncPoint& sp) const {
  const ForceStats st = sph::compute_forces(comm, box, p, active, settings_, sp);
  return {st.tree_seconds, st.loop_seconds};
}

}  // namespace gadfly::hydro::sph
