// Slope limiters (numerics.md 4.6): bounds on reconstructed face values for random neighbour
// sets, linear fields left alone, positivity, the pairwise limiter's documented cases, the list.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "gadfly/hydro/limiters/limiter_list.hpp"

namespace l = gadfly::hydro::limiters;

namespace {

struct Vec3 {
  double x, y, z;
};
double dot(const Vec3& a, const Vec3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

/// A particle at the origin with neighbours at dx[j] carrying phi[j].
struct Stencil {
  double phi_i;
  std::vector<Vec3> dx;
  std::vector<double> phi;
  double h;  // support radius H_i
};

l::CellBounds bounds_of(const Stencil& s) {
  double dmax = 0.0, dmin = 0.0, rmax = 0.0;
  for (std::size_t j = 0; j < s.dx.size(); ++j) {
    dmax = std::max(dmax, s.phi[j] - s.phi_i);
    dmin = std::min(dmin, s.phi[j] - s.phi_i);
    rmax = std::max(rmax, std::sqrt(dot(s.dx[j], s.dx[j])));
  }
  return {s.phi_i, dmax, dmin, std::max(s.h, rmax)};
}

/// Stage-1 factor alpha of limiter L for gradient g on stencil s (midpoint faces).
template <class L>
double alpha_of(const Stencil& s, const Vec3& g, const l::CellLimiterParams& p) {
  const l::CellBounds b = bounds_of(s);
  double alpha = L::cell_factor(b, std::sqrt(dot(g, g)), p);
  if constexpr (L::kNeedsNeighbourPass) {
    for (std::size_t j = 0; j < s.dx.size(); ++j) {
      const double half = 0.5 * dot(g, s.dx[j]);
      alpha = std::min(alpha, L::neighbour_factor(b, {half, half, s.phi[j] - s.phi_i}));
    }
  }
  return alpha;
}

Stencil random_stencil(std::mt19937_64& rng, int n, double phi_scale, bool positive) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.01, 1.0);
  Stencil s;
  s.h = 1.0;
  s.phi_i = positive ? pos(rng) * phi_scale : u(rng) * phi_scale;
  while (static_cast<int>(s.dx.size()) < n) {
    const Vec3 x{u(rng), u(rng), u(rng)};
    if (dot(x, x) > 1.0 || dot(x, x) < 1e-4) continue;
    s.dx.push_back(x);
    s.phi.push_back(positive ? pos(rng) * phi_scale : u(rng) * phi_scale);
  }
  return s;
}

Vec3 random_vector(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  return {scale * n(rng), scale * n(rng), scale * n(rng)};
}

}  // namespace

TEST(CellLimiters, FaceValuesWithinNeighbourExtremaOnRandomSets) {
  std::mt19937_64 rng(42);
  const l::CellLimiterParams gizmo_default{};       // alpha_lim = 0.25
  const l::CellLimiterParams gizmo_half{0.5, 0.0};  // midpoint faces within the extrema
  int gizmo_default_overshoots = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Stencil s = random_stencil(rng, 8 + trial % 40, 1.0, false);
    const l::CellBounds b = bounds_of(s);
    const Vec3 g = random_vector(rng, std::pow(10.0, -1.0 + 3.0 * (trial % 7) / 6.0));
    const double gn = std::sqrt(dot(g, g));
    const double a_arepo = alpha_of<l::ArepoCellLimiter>(s, g, {});
    const double a_tvd = alpha_of<l::TvdCellLimiter>(s, g, {});
    const double a_gizmo = alpha_of<l::GizmoCellLimiter>(s, g, gizmo_default);
    const double a_half = alpha_of<l::GizmoCellLimiter>(s, g, gizmo_half);
    EXPECT_EQ(alpha_of<l::NoLimiter>(s, g, {}), 1.0);
    const double a_lo = std::min(b.dmax, -b.dmin);
    const double tol = 1e-12;
    bool overshoot = false;
    for (std::size_t j = 0; j < s.dx.size(); ++j) {
      const double step = 0.5 * dot(g, s.dx[j]);  // to the midpoint face
      const double lo = s.phi_i + b.dmin - tol, hi = s.phi_i + b.dmax + tol;
      for (double a : {a_arepo, a_tvd, a_half}) {
        EXPECT_GE(s.phi_i + a * step, lo);
        EXPECT_LE(s.phi_i + a * step, hi);
      }
      // TVD: within the pair interval.
      EXPECT_GE(s.phi_i + a_tvd * step, std::min(s.phi_i, s.phi[j]) - tol);
      EXPECT_LE(s.phi_i + a_tvd * step, std::max(s.phi_i, s.phi[j]) + tol);
      // GIZMO alpha_lim = 0.25: |step| <= |x_f - x_i| a_lo / (alpha_lim d) <= 2 a_lo.
      EXPECT_LE(std::abs(a_gizmo * step), 2.0 * a_lo + tol);
      const double f = s.phi_i + a_gizmo * step;
      overshoot = overshoot || f > hi || f < lo;
    }
    gizmo_default_overshoots += overshoot;
    EXPECT_LE(a_gizmo * gn, a_lo / (0.25 * b.d) * (1 + 1e-12));
    // The GIZMO limiter with alpha_lim = 0.25 is the least restrictive of the four here.
    EXPECT_GE(a_gizmo, a_half);
  }
  // By design (numerics.md 4.6.1) the default GIZMO stage 1 can leave the extrema; stage 2
  // (the pairwise limiter) bounds the face values. It must actually happen on random sets.
  std::printf("  GIZMO alpha_lim = 0.25: %d of 3000 random stencils overshoot the extrema\n",
              gizmo_default_overshoots);
  EXPECT_GT(gizmo_default_overshoots, 0);
}

TEST(CellLimiters, GizmoPositivityFloor) {
  std::mt19937_64 rng(3);
  l::CellLimiterParams p;
  p.positive = true;
  p.overshoot = 0.1;  // pure-hydro variant, allows more than a_lo
  for (int trial = 0; trial < 3000; ++trial) {
    const Stencil s = random_stencil(rng, 16, std::pow(10.0, trial % 5 - 2.0), true);
    const l::CellBounds b = bounds_of(s);
    const Vec3 g = random_vector(rng, 100.0 * s.phi_i);
    const double gn = std::sqrt(dot(g, g));
    const double a = l::GizmoCellLimiter::cell_factor(b, gn, p);
    ASSERT_GE(a, 0.0);
    ASSERT_LE(a, 1.0);
    // Extrapolation to d_i stays >= phi_floor >= 1e-56 phi_i (0 up to round-off) and to any
    // face (|x_f - x_i| <= d_i / 2) strictly positive.
    EXPECT_GE(s.phi_i - a * gn * b.d, -1e-15 * s.phi_i) << trial;
    EXPECT_GT(s.phi_i - a * gn * 0.5 * b.d, 0.0) << trial;
  }
  // The floor is not needed when the gradient is small: factor 1.
  EXPECT_EQ(l::GizmoCellLimiter::cell_factor({1.0, 0.5, -0.5, 1.0}, 0.1, p), 1.0);
  EXPECT_EQ(l::GizmoCellLimiter::cell_factor({1.0, 0.5, -0.5, 1.0}, 0.0, p), 1.0);
}

TEST(CellLimiters, LinearFieldsAreNotLimited) {
  // phi = phi0 + g . x. On a cubic-lattice stencil (all sites within 2 spacings, H = 2) every
  // limiter leaves the gradient alone, for any direction of g.
  Stencil lattice;
  lattice.h = 2.0;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k) {
        const int r2 = i * i + j * j + k * k;
        if (r2 > 0 && r2 <= 4) lattice.dx.push_back({1.0 * i, 1.0 * j, 1.0 * k});
      }
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 g = random_vector(rng, 1.0);
    Stencil s = lattice;
    s.phi_i = 10.0;
    s.phi.clear();
    for (const Vec3& x : s.dx) s.phi.push_back(s.phi_i + dot(g, x));
    EXPECT_EQ(alpha_of<l::GizmoCellLimiter>(s, g, {}), 1.0) << trial;
    // The positivity rule of numerics.md 4.6.1, read literally, caps beta at
    // (phi - phi_floor) / (d |g|) with phi_floor ~ the neighbour minimum phi - a, i.e. at
    // a / (d |g|): it limits a smooth positive field 1/alpha_lim = 4 times more strictly than
    // the alpha_lim rule (here a = max_j |g . x_j| over the lattice, d = 2).
    l::CellLimiterParams p;
    p.positive = true;
    const l::CellBounds b = bounds_of(s);
    const double gn = std::sqrt(dot(g, g));
    const double a = std::min(b.dmax, -b.dmin);
    EXPECT_NEAR(alpha_of<l::GizmoCellLimiter>(s, g, p), std::min(1.0, a / (b.d * gn)), 1e-14)
        << trial;
    EXPECT_EQ(alpha_of<l::ArepoCellLimiter>(s, g, {}), 1.0) << trial;
    EXPECT_EQ(alpha_of<l::TvdCellLimiter>(s, g, {}), 1.0) << trial;
  }
  // Random isotropic sets (32 neighbours in the unit ball, H = 1): "away from extrema" means
  // a_lo >= alpha_lim d |g|, and then the GIZMO limiter must not act; it holds on most sets.
  int unlimited = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Stencil s = random_stencil(rng, 32, 1.0, false);
    const Vec3 g = random_vector(rng, 1.0);
    for (std::size_t j = 0; j < s.dx.size(); ++j) s.phi[j] = s.phi_i + dot(g, s.dx[j]);
    const l::CellBounds b = bounds_of(s);
    const double gn = std::sqrt(dot(g, g));
    const double a = l::GizmoCellLimiter::cell_factor(b, gn, {});
    if (std::min(b.dmax, -b.dmin) >= 0.25 * b.d * gn) {
      EXPECT_EQ(a, 1.0);
      ++unlimited;
    }
    EXPECT_EQ(alpha_of<l::ArepoCellLimiter>(s, g, {}), 1.0);  // midpoint faces: psi >= 2
    EXPECT_EQ(alpha_of<l::TvdCellLimiter>(s, g, {}), 1.0);
  }
  EXPECT_GT(unlimited, 1980);
}

TEST(CellLimiters, GizmoFormulaAndAlphaLim) {
  // a_lo = 0.2, a_hi = 1, d = 1, |g| = 2: beta = 0.2 / (0.25 * 2) = 0.4.
  EXPECT_DOUBLE_EQ(l::GizmoCellLimiter::cell_factor({0.0, 1.0, -0.2, 1.0}, 2.0, {}), 0.4);
  // Overshoot s = 0.1: a = 0.2 + 0.1 = 0.3 -> 0.6.
  EXPECT_DOUBLE_EQ(l::GizmoCellLimiter::cell_factor({0.0, 1.0, -0.2, 1.0}, 2.0, {0.25, 0.1}), 0.6);
  // At a local extremum (D^min = 0) the gradient is flattened.
  EXPECT_EQ(l::GizmoCellLimiter::cell_factor({0.0, 1.0, 0.0, 1.0}, 2.0, {}), 0.0);
  EXPECT_EQ(l::gizmo_alpha_lim(50.0), 0.25);
  EXPECT_DOUBLE_EQ(l::gizmo_alpha_lim(150.0), 0.375);
  EXPECT_EQ(l::gizmo_alpha_lim(1e4), 0.5);
  // AREPO: psi = D^max / dphi for an upward face step.
  EXPECT_DOUBLE_EQ(l::ArepoCellLimiter::neighbour_factor({0.0, 0.5, -1.0, 1.0}, {2.0, 2.0, 0.0}),
                   0.25);
  EXPECT_DOUBLE_EQ(l::ArepoCellLimiter::neighbour_factor({0.0, 0.5, -1.0, 1.0}, {-2.0, -2.0, 0.0}),
                   0.5);
  // TVD: opposite signs of the step and the pair difference give 0.
  EXPECT_EQ(l::TvdCellLimiter::neighbour_factor({}, {1.0, 1.0, -0.5}), 0.0);
  EXPECT_EQ(l::TvdCellLimiter::neighbour_factor({}, {0.0, 0.0, -0.5}), 1.0);
}

TEST(FaceLimiters, GizmoDocumentedCases) {
  const l::FaceLimiterParams p;  // psi1 = 0.5, psi2 = 0.375
  using G = l::GizmoFaceLimiter;
  // Equal values: phi_i whatever the extrapolation.
  EXPECT_EQ(G::limit_face(7.0, 1.0, 1.0, 0.5, p), 1.0);
  // Linear field: the extrapolation reaches the mid value exactly and is kept.
  EXPECT_EQ(G::limit_face(1.5, 1.0, 2.0, 0.5, p), 1.5);
  EXPECT_EQ(G::limit_face(1.5, 2.0, 1.0, 0.5, p), 1.5);
  EXPECT_EQ(G::limit_face(1.3, 1.0, 2.0, 0.3, p), 1.3);
  // Overshoot towards j: capped at phi_bar + psi2 Delta = 1.5 + 0.375.
  EXPECT_DOUBLE_EQ(G::limit_face(5.0, 1.0, 2.0, 0.5, p), 1.875);
  EXPECT_DOUBLE_EQ(G::limit_face(-5.0, 2.0, 1.0, 0.5, p), 1.125);
  // A milder extrapolation below phi_bar + delta_2 is kept.
  EXPECT_EQ(G::limit_face(1.7, 1.0, 2.0, 0.5, p), 1.7);
  // Extrapolation away from j (wrong way): bounded below by phi_- = phi_min - psi1 Delta.
  EXPECT_DOUBLE_EQ(G::limit_face(-3.0, 1.0, 2.0, 0.5, p), 0.5);
  EXPECT_DOUBLE_EQ(G::limit_face(9.0, 2.0, 1.0, 0.5, p), 2.5);
  EXPECT_EQ(G::limit_face(0.8, 1.0, 2.0, 0.5, p), 0.8);
  // Sign rule: phi_min - delta_1 would change sign -> phi_min^2 / (phi_min + delta_1) > 0.
  EXPECT_DOUBLE_EQ(G::limit_face(-5.0, 0.1, 1.0, 0.5, p), 0.01 / 0.55);
  // ... and for negative quantities phi_+ stays negative.
  EXPECT_DOUBLE_EQ(G::limit_face(10.0, -0.1, -1.0, 0.5, p), -0.01 / 0.55);
  // Zero stays a bound: phi_min = 0 gives phi_- = 0.
  EXPECT_EQ(G::limit_face(-1.0, 0.0, 1.0, 0.5, p), 0.0);
  // Conservative (0, 0): face values between phi_i and the mid value.
  const l::FaceLimiterParams cons{0.0, 0.0};
  EXPECT_EQ(G::limit_face(5.0, 1.0, 2.0, 0.5, cons), 1.5);
  EXPECT_EQ(G::limit_face(-5.0, 1.0, 2.0, 0.5, cons), 1.0);
  // H15 / SWIFT value psi2 = 0.25.
  EXPECT_DOUBLE_EQ(G::limit_face(5.0, 1.0, 2.0, 0.5, {0.5, 0.25}), 1.75);
  // limit_pair = limit_face on both sides.
  double fi = 5.0, fj = -5.0;
  G::limit_pair(fi, fj, 1.0, 2.0, 0.5, p);
  EXPECT_DOUBLE_EQ(fi, 1.875);
  EXPECT_DOUBLE_EQ(fj, 1.125);
}

TEST(FaceLimiters, RandomFaceValuesBoundedAndPositive) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(1e-3, 1.0), frac_d(0.2, 0.8);
  const l::FaceLimiterParams p;
  for (int n = 0; n < 20000; ++n) {
    const bool positive = n % 2 == 0;
    const double phi_i = positive ? pos(rng) : u(rng);
    const double phi_j = positive ? pos(rng) : u(rng);
    const double frac = n % 3 == 0 ? 0.5 : frac_d(rng);
    const double f0 = phi_i + 3.0 * u(rng);  // arbitrary (even wrong-signed) extrapolation
    const double lo = std::min(phi_i, phi_j), hi = std::max(phi_i, phi_j);
    const double delta = hi - lo;
    const double f = l::GizmoFaceLimiter::limit_face(f0, phi_i, phi_j, frac, p);
    EXPECT_GE(f, lo - p.psi1 * delta - 1e-15);
    EXPECT_LE(f, hi + p.psi1 * delta + 1e-15);
    if (positive) {
      EXPECT_GT(f, 0.0) << n;
    }
    // Conservative GIZMO and minmod: within the pair interval.
    const double fc = l::GizmoFaceLimiter::limit_face(f0, phi_i, phi_j, frac, {0.0, 0.0});
    EXPECT_GE(fc, lo);
    EXPECT_LE(fc, hi);
    const double fm = l::MinmodFaceLimiter::limit_face(f0, phi_i, phi_j, frac, p);
    EXPECT_GE(fm, lo - 1e-15);
    EXPECT_LE(fm, hi + 1e-15);
    EXPECT_EQ(l::NoLimiter::limit_face(f0, phi_i, phi_j, frac, p), f0);
  }
  // Minmod: a consistent, smaller slope is kept; a steeper one is cut at phi_j; opposite 0.
  EXPECT_DOUBLE_EQ(l::MinmodFaceLimiter::limit_face(1.2, 1.0, 2.0, 0.5, p), 1.2);
  EXPECT_DOUBLE_EQ(l::MinmodFaceLimiter::limit_face(3.0, 1.0, 2.0, 0.5, p), 1.5);
  EXPECT_EQ(l::MinmodFaceLimiter::limit_face(0.5, 1.0, 2.0, 0.5, p), 1.0);
}

TEST(FaceLimiters, TwoStageGizmoOnRandomStencils) {
  // Stage 1 (GIZMO cell, alpha_lim 0.25) then stage 2 (GIZMO pairwise) on random positive
  // fields: every face value lies in [phi_-, phi_+] of its pair and stays positive.
  std::mt19937_64 rng(8);
  l::CellLimiterParams cp;
  cp.positive = true;
  for (int trial = 0; trial < 1000; ++trial) {
    const Stencil s = random_stencil(rng, 32, 1.0, true);
    const Vec3 g = random_vector(rng, 5.0);
    const double a = alpha_of<l::GizmoCellLimiter>(s, g, cp);
    for (std::size_t j = 0; j < s.dx.size(); ++j) {
      const double f0 = s.phi_i + a * 0.5 * dot(g, s.dx[j]);
      const double f = l::GizmoFaceLimiter::limit_face(f0, s.phi_i, s.phi[j], 0.5, {});
      const double lo = std::min(s.phi_i, s.phi[j]), hi = std::max(s.phi_i, s.phi[j]);
      EXPECT_GT(f, 0.0);
      EXPECT_GE(f, lo - 0.5 * (hi - lo) - 1e-15);
      EXPECT_LE(f, hi + 0.5 * (hi - lo) + 1e-15);
    }
  }
}

TEST(LimiterList, SelectorsNamesAndDispatch) {
  static_assert(std::is_same_v<l::CellLimiter<l::CellLimiterKind::Gizmo>, l::GizmoCellLimiter>);
  static_assert(std::is_same_v<l::CellLimiter<l::CellLimiterKind::Arepo>, l::ArepoCellLimiter>);
  static_assert(std::is_same_v<l::CellLimiter<l::CellLimiterKind::Tvd>, l::TvdCellLimiter>);
  static_assert(std::is_same_v<l::CellLimiter<l::CellLimiterKind::None>, l::NoLimiter>);
  static_assert(std::is_same_v<l::FaceLimiter<l::FaceLimiterKind::Gizmo>, l::GizmoFaceLimiter>);
  static_assert(std::is_same_v<l::FaceLimiter<l::FaceLimiterKind::Minmod>, l::MinmodFaceLimiter>);
  static_assert(std::is_same_v<l::FaceLimiter<l::FaceLimiterKind::None>, l::NoLimiter>);
  for (l::CellLimiterKind k : l::kCellLimiterKinds) {
    EXPECT_EQ(l::cell_limiter_from_name(l::cell_limiter_name(k)), k);
    EXPECT_EQ(
        l::dispatch_cell_limiter(k, [](auto lim) { return std::string(decltype(lim)::kName); }),
        l::cell_limiter_name(k));
  }
  for (l::FaceLimiterKind k : l::kFaceLimiterKinds) {
    EXPECT_EQ(l::face_limiter_from_name(l::face_limiter_name(k)), k);
    EXPECT_EQ(
        l::dispatch_face_limiter(k, [](auto lim) { return std::string(decltype(lim)::kName); }),
        l::face_limiter_name(k));
  }
  // The parameter names of numerics.md 4.6.
  for (const char* name : {"gizmo", "arepo", "tvd", "none"}) {
    EXPECT_TRUE(l::cell_limiter_from_name(name).has_value()) << name;
  }
  for (const char* name : {"gizmo", "minmod", "none"}) {
    EXPECT_TRUE(l::face_limiter_from_name(name).has_value()) << name;
  }
  EXPECT_FALSE(l::cell_limiter_from_name("minmod").has_value());
  double g[3] = {3.0, 0.0, 4.0};
  EXPECT_EQ(l::gradient_norm(g), 5.0);
  l::scale_gradient(g, 0.5);
  EXPECT_EQ(g[2], 2.0);
}
