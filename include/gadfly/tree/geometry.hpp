/// @file geometry.hpp  Simulation box, nearest periodic image and point-to-box distances.
///
/// Shared by the tree and by the MPI layer (which ranks' domains a query of radius H reaches).
/// A periodic axis of length L wraps a separation d to its nearest image in [-L/2, L/2]; an open
/// axis leaves it alone. Points on periodic axes must lie within L/4 of the box (see
/// wrap_component). Boxes may be non-cubic (e.g. 140 x 1 x 1). 1D and 2D runs keep the
/// unused coordinates at zero, so every function here may loop over all three axes.
#pragma once

#include <array>
#include <cmath>

#include "gadfly/base/box.hpp"
#include "gadfly/base/types.hpp"

namespace gadfly::tree {

/// The simulation volume (base/box.hpp), shared with the rest of the code.
using Box = gadfly::Box;

/// Wrap one separation component d to its nearest image on an axis of length L (half_L = L/2):
/// the result lies in [-L/2, L/2] provided |d| < 3L/2, which holds when both points lie within
/// L/4 of the box (positions are kept wrapped into it). An open axis uses L = 0 and
/// half_L = +inf, which leaves d unchanged. Compiles to compares and selects; the tree's inner
/// loop and brute-force checks share it, so their separations are bit-identical.
inline double wrap_component(double d, double L, double half_L) {
  return d > half_L ? d - L : (d < -half_L ? d + L : d);
}

/// Per-axis wrap lengths of a box: L and L/2 on periodic axes, 0 and +inf on open ones.
struct PeriodicWrap {
  Vec3 L{0.0, 0.0, 0.0};
  Vec3 half_L{HUGE_VAL, HUGE_VAL, HUGE_VAL};

  PeriodicWrap() = default;
  /// Wrap lengths for box (open axes never wrap).
  explicit PeriodicWrap(const Box& box) {
    for (int a = 0; a < 3; ++a) {
      if (box.periodic[a]) {
        L[a] = box.len[a];
        half_L[a] = 0.5 * box.len[a];
      }
    }
  }
  /// Nearest image of component a of a separation (|d| < 3L/2, see wrap_component).
  double wrap(double d, int a) const { return wrap_component(d, L[a], half_L[a]); }
};

/// Nearest periodic image of the separation d (each periodic component into [-L/2, L/2]);
/// requires |d_a| < 3L/2 (points within L/4 of the box).
inline Vec3 nearest_image(Vec3 d, const Box& box) {
  const PeriodicWrap w(box);
  for (int a = 0; a < 3; ++a) d[a] = w.wrap(d[a], a);
  return d;
}

/// Squared distance from point x to the nearest periodic image of the axis-aligned box
/// [lo, hi] (0 inside). Per axis: gap = max(0, |wrap(x - c)| - (hi - lo)/2), c = (lo + hi)/2,
/// which is exact for any box width (the minimum over images factorises over axes).
inline double distance2_to_box(const Vec3& x, const Vec3& lo, const Vec3& hi, const Box& box) {
  const PeriodicWrap w(box);
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double c = 0.5 * (lo[a] + hi[a]);
    const double half = 0.5 * (hi[a] - lo[a]);
    const double gap = std::fabs(w.wrap(x[a] - c, a)) - half;
    if (gap > 0.0) d2 += gap * gap;
  }
  return d2;
}

/// Largest search radius for which the nearest image alone is complete: min over periodic
/// axes a < Dim of len[a]/2 (infinity if none is periodic).
template <int Dim>
inline double max_search_radius(const Box& box) {
  double r = HUGE_VAL;
  for (int a = 0; a < Dim; ++a)
    if (box.periodic[a] && 0.5 * box.len[a] < r) r = 0.5 * box.len[a];
  return r;
}

}  // namespace gadfly::tree
