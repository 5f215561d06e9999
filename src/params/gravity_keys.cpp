// TreePM's keys (internal.hpp): PMGRID acts only with self-gravity, ASMTH and RCUT only with a
// mesh. Whether the box is a periodic cube is known only from the ICs (core/simulation.cpp).
// And the keys of comoving runs: scale factors and a matter density.
#include <string>
#include <variant>
#include <vector>

#include "gadfly/base/types.hpp"
#include "internal.hpp"

namespace gadfly::params::detail {

void pm_check(const ParameterSetBuilder& set, const std::string& file,
              std::vector<std::string>& errors) {
  auto given = [&](const char* key) {  // given with a valid value other than the default
    const std::size_t k = index_of(key);
    return set.line(k) > 0 && !std::holds_alternative<std::monostate>(set.value(k)) &&
           set.value(k) != schema()[k].default_value;
  };
  auto line = [&](const char* key) { return file + ":" + std::to_string(set.line(index_of(key))); };
  const Value& grid = set.value(index_of("PMGRID"));
  const bool mesh = std::holds_alternative<long long>(grid) && std::get<long long>(grid) > 0;
  const Value& sg = set.value(index_of("SelfGravityOn"));
  const bool self_gravity = std::holds_alternative<long long>(sg) && std::get<long long>(sg) == 1;
  if (mesh && !self_gravity)
    errors.push_back(line("PMGRID") +
                     ": key 'PMGRID' is > 0 but SelfGravityOn is 0: the PM mesh computes "
                     "self-gravity; expected SelfGravityOn 1 or PMGRID 0");
  for (const char* key : {"ASMTH", "RCUT", "MaxRMSDisplacementFac"})
    if (given(key) && !mesh)
      errors.push_back(line(key) + ": key '" + key +
                       "' acts on TreePM only, and PMGRID is 0: expected PMGRID > 0 or no such "
                       "line");
}

void cosmology_check(const ParameterSetBuilder& set, const std::string& file,
                     std::vector<std::string>& errors) {
  const Value& on = set.value(index_of("ComovingIntegrationOn"));
  const bool comoving = std::holds_alternative<long long>(on) && std::get<long long>(on) == 1;
  if (!comoving) {
    // A physical maximum of the softening acts only where the softening is comoving.
    for (int c = 0; c < kNumTypes; ++c) {
      const std::string key = "SofteningMaxPhysClass" + std::to_string(c);
      const std::size_t k = index_of(key);
      const Value& v = set.value(k);
      if (set.line(k) > 0 && std::holds_alternative<double>(v) && std::get<double>(v) > 0)
        errors.push_back(file + ":" + std::to_string(set.line(k)) + ": key '" + key +
                         "' acts in comoving runs only, and ComovingIntegrationOn is 0: expected "
                         "ComovingIntegrationOn 1 or no such line");
    }
    const std::size_t k = index_of("ICVelocitiesArePeculiar");
    const Value& pec = set.value(k);
    if (set.line(k) > 0 && std::holds_alternative<long long>(pec) && std::get<long long>(pec) == 1)
      errors.push_back(file + ":" + std::to_string(set.line(k)) +
                       ": key 'ICVelocitiesArePeculiar' is 1 but ComovingIntegrationOn is 0: the "
                       "velocity convention is that of comoving ICs; expected "
                       "ComovingIntegrationOn 1 or no such line");
    return;
  }
  auto number = [&](const char* key, double& out) {
    const Value& v = set.value(index_of(key));
    if (!std::holds_alternative<double>(v)) return false;
    out = std::get<double>(v);
    return true;
  };
  auto at = [&](const char* key) {
    const int line = set.line(index_of(key));
    return file + (line > 0 ? ":" + std::to_string(line) : std::string());
  };
  double v = 0;
  for (const char* key : {"TimeBegin", "TimeMax", "TimeOfFirstSnapshot"})
    if (number(key, v) && !(v > 0))
      errors.push_back(at(key) + ": key '" + key + "' is " + std::to_string(v) +
                       " but ComovingIntegrationOn is 1: it is a scale factor; expected > 0");
  for (const char* key : {"TimeBetSnapshot", "TimeBetStatistics"})
    if (number(key, v) && !(v > 1))
      errors.push_back(at(key) + ": key '" + key + "' is " + std::to_string(v) +
                       " but ComovingIntegrationOn is 1: it is the factor in a from one output "
                       "to the next (GADGET); expected > 1");
  if (number("Omega0", v) && !(v > 0))
    errors.push_back(at("Omega0") + ": key 'Omega0' is " + std::to_string(v) +
                     " but ComovingIntegrationOn is 1: expected the matter density parameter, "
                     "> 0");
}

}  // namespace gadfly::params::detail
