/// @file limiter_list.hpp  The lists of cell and face limiters and their compile-time selectors
/// (numerics.md 4.6: MFM_CELL_LIMITER = gizmo|arepo|tvd|none, MFM_FACE_LIMITER =
/// gizmo|minmod|none; DESIGN.md 8). Adding a limiter touches its own header and this list.
#pragma once

#include <optional>
#include <string_view>

#include "gadfly/hydro/limiters/arepo_cell.hpp"
#include "gadfly/hydro/limiters/gizmo_cell.hpp"
#include "gadfly/hydro/limiters/gizmo_face.hpp"
#include "gadfly/hydro/limiters/minmod_face.hpp"
#include "gadfly/hydro/limiters/no_limiter.hpp"
#include "gadfly/hydro/limiters/tvd_cell.hpp"

namespace gadfly::hydro::limiters {

/// Stage-1 (cell) limiter choice; default Gizmo.
enum class CellLimiterKind { Gizmo, Arepo, Tvd, None };
/// Stage-2 (face) limiter choice; default Gizmo.
enum class FaceLimiterKind { Gizmo, Minmod, None };

namespace detail {
template <CellLimiterKind K>
struct CellSelect;
template <>
struct CellSelect<CellLimiterKind::Gizmo> {
  using type = GizmoCellLimiter;
};
template <>
struct CellSelect<CellLimiterKind::Arepo> {
  using type = ArepoCellLimiter;
};
template <>
struct CellSelect<CellLimiterKind::Tvd> {
  using type = TvdCellLimiter;
};
template <>
struct CellSelect<CellLimiterKind::None> {
  using type = NoLimiter;
};
template <FaceLimiterKind K>
struct FaceSelect;
template <>
struct FaceSelect<FaceLimiterKind::Gizmo> {
  using type = GizmoFaceLimiter;
};
template <>
struct FaceSelect<FaceLimiterKind::Minmod> {
  using type = MinmodFaceLimiter;
};
template <>
struct FaceSelect<FaceLimiterKind::None> {
  using type = NoLimiter;
};
}  // namespace detail

/// The cell limiter type named by K.
template <CellLimiterKind K>
using CellLimiter = typename detail::CellSelect<K>::type;
/// The face limiter type named by K.
template <FaceLimiterKind K>
using FaceLimiter = typename detail::FaceSelect<K>::type;

inline constexpr CellLimiterKind kCellLimiterKinds[] = {
    CellLimiterKind::Gizmo, CellLimiterKind::Arepo, CellLimiterKind::Tvd, CellLimiterKind::None};
inline constexpr FaceLimiterKind kFaceLimiterKinds[] = {
    FaceLimiterKind::Gizmo, FaceLimiterKind::Minmod, FaceLimiterKind::None};

/// Parameter name (kName) of cell limiter k.
inline constexpr const char* cell_limiter_name(CellLimiterKind k) {
  switch (k) {
    case CellLimiterKind::Gizmo:
      return CellLimiter<CellLimiterKind::Gizmo>::kName;
    case CellLimiterKind::Arepo:
      return CellLimiter<CellLimiterKind::Arepo>::kName;
    case CellLimiterKind::Tvd:
      return CellLimiter<CellLimiterKind::Tvd>::kName;
    case CellLimiterKind::None:
      return CellLimiter<CellLimiterKind::None>::kName;
  }
  return "";
}

/// Parameter name (kName) of face limiter k.
inline constexpr const char* face_limiter_name(FaceLimiterKind k) {
  switch (k) {
    case FaceLimiterKind::Gizmo:
      return FaceLimiter<FaceLimiterKind::Gizmo>::kName;
    case FaceLimiterKind::Minmod:
      return FaceLimiter<FaceLimiterKind::Minmod>::kName;
    case FaceLimiterKind::None:
      return FaceLimiter<FaceLimiterKind::None>::kName;
  }
  return "";
}

/// Cell limiter named `name` (MFM_CELL_LIMITER), or nullopt.
inline std::optional<CellLimiterKind> cell_limiter_from_name(std::string_view name) {
  for (CellLimiterKind k : kCellLimiterKinds) {
    if (name == cell_limiter_name(k)) return k;
  }
  return std::nullopt;
}

/// Face limiter named `name` (MFM_FACE_LIMITER), or nullopt.
inline std::optional<FaceLimiterKind> face_limiter_from_name(std::string_view name) {
  for (FaceLimiterKind k : kFaceLimiterKinds) {
    if (name == face_limiter_name(k)) return k;
  }
  return std::nullopt;
}

/// Calls f(Limiter{}) with the cell limiter of kind k (run-time choice, inlined pair code).
template <class F>
decltype(auto) dispatch_cell_limiter(CellLimiterKind k, F&& f) {
  switch (k) {
    case CellLimiterKind::Arepo:
      return f(CellLimiter<CellLimiterKind::Arepo>{});
    case CellLimiterKind::Tvd:
      return f(CellLimiter<CellLimiterKind::Tvd>{});
    case CellLimiterKind::None:
      return f(CellLimiter<CellLimiterKind::None>{});
    case CellLimiterKind::Gizmo:
      break;
  }
  return f(CellLimiter<CellLimiterKind::Gizmo>{});
}

/// Calls f(Limiter{}) with the face limiter of kind k.
template <class F>
decltype(auto) dispatch_face_limiter(FaceLimiterKind k, F&& f) {
  switch (k) {
    case FaceLimiterKind::Minmod:
      return f(FaceLimiter<FaceLimiterKind::Minmod>{});
    case FaceLimiterKind::None:
      return f(FaceLimiter<FaceLimiterKind::None>{});
    case FaceLimiterKind::Gizmo:
      break;
  }
  return f(FaceLimiter<FaceLimiterKind::Gizmo>{});
}

}  // namespace gadfly::hydro::limiters
