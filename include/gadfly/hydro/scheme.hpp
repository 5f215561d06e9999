/// @file scheme.hpp  The hydro scheme this build compiles (GADFLY_HYDRO), as one type with the
/// hooks of scheme_hooks.hpp: the run holds a hydro::Scheme and never names SPH or MFM.
#pragma once

#include <type_traits>

#include "gadfly/build_config.hpp"
#include "gadfly/hydro/mfm/mfm_hooks.hpp"
#include "gadfly/hydro/sph/sph_hooks.hpp"

namespace gadfly::hydro {

/// SphScheme or MfmScheme.
using Scheme =
    std::conditional_t<config::kHydro == config::HydroKind::MFM, mfm::MfmScheme, sph::SphScheme>;

}  // namespace gadfly::hydro
