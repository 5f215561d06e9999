#include "gadfly/base/config_info.hpp"

#include "gadfly/build_config.hpp"
#include "gadfly/git_hash.hpp"

namespace gadfly {

std::vector<std::pair<std::string, std::string>> build_configuration() {
  using namespace config;
  std::vector<std::pair<std::string, std::string>> out = {
      {"GADFLY_VERSION", std::string(kVersion)},
      {"GADFLY_GIT_HASH", std::string(kGitHash)},
      {"GADFLY_CONFIG_NAME", kConfigName.empty() ? "custom" : std::string(kConfigName)},
      {"GADFLY_DIM", std::to_string(kDim)},
      {"GADFLY_DOUBLE", kDoublePrecision ? "ON" : "OFF"},
      {"GADFLY_KERNEL", std::string(kKernelName)},
      {"GADFLY_HYDRO", std::string(kHydroName)},
      {"GADFLY_BUILD_TYPE", std::string(kBuildType)},
  };
  if constexpr (kHydro == HydroKind::MFM) {
    out.insert(out.end() - 1, {"GADFLY_RIEMANN", std::string(kRiemannName)});
    out.insert(out.end() - 1, {"GADFLY_LIMITER", std::string(kLimiterName)});
  }
  return out;
}

std::string format_build_configuration() {
  std::string out;
  for (const auto& [name, value] : build_configuration()) out += name + "=" + value + "\n";
  return out;
}

}  // namespace gadfly
