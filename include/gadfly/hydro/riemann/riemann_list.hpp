/// @file riemann_list.hpp  The list of Riemann solvers and the compile-time selector.
///
/// Every solver is a type with the static interface
///   kName, StarState solve(const PrimitiveState& L, const PrimitiveState& R, const GasLaw&),
///   FaceFlux flux(const PrimitiveState& L, const PrimitiveState& R, const GasLaw&)
/// (DESIGN.md 8). Adding a solver touches its own header and this list. The MFM default is
/// the fall-back chain of solver_chain.hpp (HLLC first), which has its own counters argument.
#pragma once

#include <optional>
#include <string_view>

#include "gadfly/hydro/riemann/exact.hpp"
#include "gadfly/hydro/riemann/hll.hpp"
#include "gadfly/hydro/riemann/hllc.hpp"

namespace gadfly::hydro::riemann {

/// Riemann solver choice.
enum class RiemannKind { Exact, Hll, Hllc };

namespace detail {
template <RiemannKind K>
struct RiemannSelect;
template <>
struct RiemannSelect<RiemannKind::Exact> {
  using type = ExactRiemann;
};
template <>
struct RiemannSelect<RiemannKind::Hll> {
  using type = HllRiemann;
};
template <>
struct RiemannSelect<RiemannKind::Hllc> {
  using type = HllcRiemann;
};
}  // namespace detail

/// The solver type named by K.
template <RiemannKind K>
using RiemannSolver = typename detail::RiemannSelect<K>::type;

/// Every kind, in list order.
inline constexpr RiemannKind kRiemannKinds[] = {RiemannKind::Exact, RiemannKind::Hll,
                                                RiemannKind::Hllc};

/// Name of the solver of kind k (its kName).
inline constexpr const char* riemann_name(RiemannKind k) {
  switch (k) {
    case RiemannKind::Exact:
      return RiemannSolver<RiemannKind::Exact>::kName;
    case RiemannKind::Hll:
      return RiemannSolver<RiemannKind::Hll>::kName;
    case RiemannKind::Hllc:
      return RiemannSolver<RiemannKind::Hllc>::kName;
  }
  return "";
}

/// Kind whose kName is `name`, or nullopt (for run-time parameters).
inline std::optional<RiemannKind> riemann_kind_from_name(std::string_view name) {
  for (RiemannKind k : kRiemannKinds) {
    if (name == riemann_name(k)) return k;
  }
  return std::nullopt;
}

/// Calls f(Solver{}) with the solver of kind k: run-time choice, inlined pair code.
template <class F>
decltype(auto) dispatch_riemann(RiemannKind k, F&& f) {
  switch (k) {
    case RiemannKind::Exact:
      return f(RiemannSolver<RiemannKind::Exact>{});
    case RiemannKind::Hll:
      return f(RiemannSolver<RiemannKind::Hll>{});
    case RiemannKind::Hllc:
      break;
  }
  return f(RiemannSolver<RiemannKind::Hllc>{});
}

}  // namespace gadfly::hydro::riemann
