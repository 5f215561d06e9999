// Keys that only one hydro scheme reads (internal.hpp): a build of the other scheme refuses
// them unless they hold their default, which is what the build runs with anyway (and what
// parameters-usedvalues of the other build lists).
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "gadfly/build_config.hpp"
#include "internal.hpp"

namespace gadfly::params::detail {

void scheme_check(const ParameterSetBuilder& set, const std::string& file,
                  std::vector<std::string>& errors) {
  // What src/hydro/sph and src/hydro/mfm read besides the keys both schemes share.
  static const char* const kSphOnly[] = {
      "ArtBulkViscConst",     "ArtCondConstant",         "ViscosityAlphaMax", "ViscosityAlphaMin",
      "ViscosityDecayLength", "ViscosityReconstruction", "ViscositySwitch"};
  static const char* const kMfmOnly[] = {"MfmDualEnergyEta", "MfmEntropicSwitch",
                                         "MfmNeighbourControl", "MfmSlopeLimiterTolerance"};
  constexpr bool kSph = config::kHydro == config::HydroKind::SPH;
  const std::string other = kSph ? "MFM" : "SPH";
  auto check = [&](const char* key) {
    const std::size_t k = index_of(key);
    const int line = set.line(k);
    const Value& value = set.value(k);
    // Absent, broken (its error is reported already) or the default: nothing to say.
    if (line == 0 || std::holds_alternative<std::monostate>(value) ||
        value == schema()[k].default_value)
      return;
    errors.push_back(file + ":" + std::to_string(line) + ": key '" + key + "' acts on " + other +
                     " builds only, and this build is " + std::string(config::kHydroName) +
                     " (GADFLY_HYDRO): remove the line, or "
                     "run a GADFLY_HYDRO=" +
                     other + " build");
  };
  if constexpr (kSph)
    for (const char* key : kMfmOnly) check(key);
  else
    for (const char* key : kSphOnly) check(key);
}

}  // namespace gadfly::params::detail
