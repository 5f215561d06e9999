/// @file mfm_config.hpp  The build's MFM configuration as types (GADFLY_RIEMANN,
/// GADFLY_LIMITER, GADFLY_KERNEL; docs/build-switches.md), so the pair code inlines them.
#pragma once

#include <type_traits>

#include "gadfly/build_config.hpp"
#include "gadfly/hydro/limiters/limiter_list.hpp"
#include "gadfly/hydro/riemann/riemann_list.hpp"
#include "gadfly/hydro/riemann/solver_chain.hpp"
#include "gadfly/kernels/kernels.hpp"

namespace gadfly::hydro::mfm {

/// Riemann solver of the build: HLLC = GIZMO's chain (numerics.md 4.9.5), HLL and exact fall
/// back to that chain when they fail (counted).
using BuildSolver =
    std::conditional_t<config::kRiemann == config::RiemannChoice::Exact, riemann::ExactRiemann,
                       std::conditional_t<config::kRiemann == config::RiemannChoice::Hll,
                                          riemann::HllRiemann, riemann::SolverChain>>;

namespace detail {
template <config::LimiterChoice L>
struct LimiterSet;
template <>
struct LimiterSet<config::LimiterChoice::Gizmo> {  // numerics.md 4.6.1 + 4.6.4 (default)
  using Cell = limiters::GizmoCellLimiter;
  using Face = limiters::GizmoFaceLimiter;
};
template <>
struct LimiterSet<config::LimiterChoice::Arepo> {  // Springel 2010 cell + GIZMO face
  using Cell = limiters::ArepoCellLimiter;
  using Face = limiters::GizmoFaceLimiter;
};
template <>
struct LimiterSet<config::LimiterChoice::Tvd> {  // Hess & Springel 2010 cell + minmod face
  using Cell = limiters::TvdCellLimiter;
  using Face = limiters::MinmodFaceLimiter;
};
template <>
struct LimiterSet<config::LimiterChoice::None> {
  using Cell = limiters::NoLimiter;
  using Face = limiters::NoLimiter;
};
}  // namespace detail

using BuildCellLimiter = detail::LimiterSet<config::kLimiter>::Cell;
using BuildFaceLimiter = detail::LimiterSet<config::kLimiter>::Face;
using BuildKernel = kernels::DefaultKernel<config::kDim>;

}  // namespace gadfly::hydro::mfm
