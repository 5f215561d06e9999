// Keys that gadfly refuses by name (internal.hpp): GADGET-4 keys until the physics that makes
// them act exists, and GADGET-2/GIZMO keys with what to use instead.
#include <string_view>
#include <unordered_map>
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
      {"MinGasHsmlFractional",
       "a floor on H relative to the gravitational softening is not implemented (MaxHsml "
       "bounds H from above)"},
      {"Hubble",
       "gadfly derives H0 in internal units from the unit system (100 km/s/Mpc times "
       "UnitLength_in_cm / UnitVelocity_in_cm_per_s, with h-scaled units)"},
  };
  return keys;
}

std::string_view not_implemented_reason(std::string_view name) {
  for (const auto& [key, why] : not_implemented_keys())
    if (key == name) return why;
  return {};
}

std::string_view foreign_key_hint(std::string_view name) {
  // Keys a GADGET or GIZMO user may bring along, with what gadfly does instead. They stay errors
  // (a silently ignored key is a silently different run) but the message says what to do.
  static const std::unordered_map<std::string_view, std::string_view> hints = {
      {"PeriodicBoundariesOn", "GADGET-2 key: gadfly makes the box periodic when BoxSize > 0"},
      {"NumFilesWrittenInParallel", "GADGET-2 key: use MaxFilesWithConcurrentIO"},
      {"TypeOfTimestepCriterion", "GADGET-2 key without effect: remove it"},
      {"EnergyFile", "GADGET-2 key: log files have fixed names in OutputDir; remove it"},
      {"InfoFile", "GADGET-2 key: log files have fixed names in OutputDir; remove it"},
      {"TimingsFile", "GADGET-2 key: log files have fixed names in OutputDir; remove it"},
      {"CpuFile", "GADGET-2 key: log files have fixed names in OutputDir; remove it"},
      {"RestartFile", "GADGET-2 key: restart files have fixed names in OutputDir; remove it"},
      {"BufferSize", "GADGET-2 key: memory is managed automatically (see MaxMemSize); remove it"},
      {"PartAllocFactor", "GADGET-2 key: memory is managed automatically; remove it"},
      {"TreeAllocFactor", "GADGET-2 key: memory is managed automatically; remove it"},
      {"ResubmitOn", "GADGET-2 key: not supported; resubmit from the job script (file 'cont')"},
      {"ResubmitCommand", "GADGET-2 key: not supported; resubmit from the job script"},
  };
  auto it = hints.find(name);
  return it == hints.end() ? std::string_view() : it->second;
}

}  // namespace gadfly::params::detail
