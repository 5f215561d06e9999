// GADGET-4 keys that gadfly refuses by name until the physics that makes them act exists
// (internal.hpp).
#include <string_view>
#include <utility>
#include <vector>

#include "internal.hpp"

namespace gadfly::params::detail {

const std::vector<std::pair<std::string_view, std::string_view>>& not_implemented_keys() {
  // GADGET-4 keys of physics gadfly does not have yet. Giving one is an error (a key that is
  // accepted and then ignored is a silently different run); each comes back into the schema
  // with the module that makes it act.
  static const std::vector<std::pair<std::string_view, std::string_view>> keys = {
      {"ErrTolThetaMax",
       "GADGET-4's upper bound on the opening angle of the relative "
       "criterion is not implemented; the 0.6 l rule guards against wide nodes"},
      {"SofteningMaxPhysClass0", "a maximum physical softening needs comoving integration"},
      {"SofteningMaxPhysClass1", "a maximum physical softening needs comoving integration"},
      {"SofteningMaxPhysClass2", "a maximum physical softening needs comoving integration"},
      {"SofteningMaxPhysClass3", "a maximum physical softening needs comoving integration"},
      {"SofteningMaxPhysClass4", "a maximum physical softening needs comoving integration"},
      {"SofteningMaxPhysClass5", "a maximum physical softening needs comoving integration"},
      {"MinGasHsmlFractional",
       "it is relative to the gravitational softening, which arrives with "
       "self-gravity; use MaxHsml for an upper bound"},
      {"Hubble", "H0 in internal units arrives with comoving integration (cosmology)"},
      {"ICVelocitiesArePeculiar",
       "the velocity convention of comoving ICs arrives with comoving "
       "integration (cosmology)"},
      {"CpuTimeBetRestartFile",
       "restart files are not written yet; TimeLimitCPU ends a run with "
       "a final snapshot"},
  };
  return keys;
}

std::string_view not_implemented_reason(std::string_view name) {
  for (const auto& [key, why] : not_implemented_keys())
    if (key == name) return why;
  return {};
}

}  // namespace gadfly::params::detail
