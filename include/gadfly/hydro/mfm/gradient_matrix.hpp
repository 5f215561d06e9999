/// @file gradient_matrix.hpp  The MFM least-squares geometry of one particle (numerics.md
/// 4.3-4.4; Hopkins 2015, "H15", eqs. 12-18): the inverse B_i = E_i^-1 of the second-moment
/// matrix E_i = sum_j (x_j - x_i)(x_j - x_i)^T W(r_ij, H_i) with GIZMO's condition number and
/// Tikhonov regularisation, the face-closure error, and the effective face area A_ij.
/// Header-only and templated on the dimension so that the pair code inlines.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "gadfly/base/types.hpp"

namespace gadfly::hydro::mfm {

inline constexpr double kNCondDanger = 1e3;                   ///< numerics.md 4.3 item 3 (GIZMO)
inline constexpr double kNCondThreshold = 10 * kNCondDanger;  ///< regularise at or above this

/// Symmetric D x D block of s (xx, yy, zz, xy, xz, yz) as an Eigen matrix.
template <int D>
Eigen::Matrix<double, D, D> to_matrix(const Sym3& s) {
  Eigen::Matrix<double, D, D> m;
  const int idx[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b) m(a, b) = s[idx[a][b]];
  return m;
}

/// The symmetric matrix m (D x D) as a Sym3, unused entries 0.
template <int D>
Sym3 from_matrix(const Eigen::Matrix<double, D, D>& m) {
  Sym3 s{0, 0, 0, 0, 0, 0};
  for (int a = 0; a < D; ++a) s[a] = m(a, a);
  if constexpr (D >= 2) s[3] = 0.5 * (m(0, 1) + m(1, 0));
  if constexpr (D >= 3) {
    s[4] = 0.5 * (m(0, 2) + m(2, 0));
    s[5] = 0.5 * (m(1, 2) + m(2, 1));
  }
  return s;
}

/// y = S x for a symmetric S (Sym3 layout), on the first D components.
template <int D>
inline Vec3 sym_mul(const Sym3& s, const Vec3& x) {
  if constexpr (D == 1) {
    return {s[0] * x[0], 0, 0};
  } else if constexpr (D == 2) {
    return {s[0] * x[0] + s[3] * x[1], s[3] * x[0] + s[1] * x[1], 0};
  } else {
    return {s[0] * x[0] + s[3] * x[1] + s[4] * x[2], s[3] * x[0] + s[1] * x[1] + s[5] * x[2],
            s[4] * x[0] + s[5] * x[1] + s[2] * x[2]};
  }
}

/// s += w x x^T on the first D components.
template <int D>
inline void add_outer(Sym3& s, const Vec3& x, double w) {
  s[0] += w * x[0] * x[0];
  if constexpr (D >= 2) {
    s[1] += w * x[1] * x[1];
    s[3] += w * x[0] * x[1];
  }
  if constexpr (D >= 3) {
    s[2] += w * x[2] * x[2];
    s[4] += w * x[0] * x[2];
    s[5] += w * x[1] * x[2];
  }
}

/// B_i, its condition number and whether it had to be regularised.
struct InverseResult {
  Sym3 B{0, 0, 0, 0, 0, 0};
  double n_cond = 1;  ///< max[1, |E|_F |E^-1|_F / D] of the matrix actually inverted
  bool regularised = false;
  bool singular = false;  ///< det = 0 or not finite: B = 0 (callers fall back to SPH faces)
};

/// GIZMO condition number max[1, |E|_F |E^-1|_F / D] (numerics.md 4.3).
template <int D>
double condition_number(const Eigen::Matrix<double, D, D>& e,
                        const Eigen::Matrix<double, D, D>& inv) {
  return std::max(1.0, e.norm() * inv.norm() / D);
}

/// Inverse of E (accumulated with plain W, support H) with the regularisation of numerics.md
/// 4.3: normalise by H^(2-D), invert (Eigen's cofactor formulas for D <= 3), and while
/// N_cond >= 1e4 add eps I, eps_0 = 1.05 tr(E)/(D 1e4), eps *= 1.2 (at most 200 times).
template <int D>
InverseResult invert_gradient_matrix(const Sym3& E, double H) {
  using M = Eigen::Matrix<double, D, D>;
  InverseResult out;
  const double scale = std::pow(H, D - 2);  // E_hat = E H^(D-2) is dimensionless
  const M e = to_matrix<D>(E) * scale;
  auto invert = [](const M& m, M& inv) {
    const double det = m.determinant();
    if (!(std::abs(det) > 0) || !std::isfinite(det)) return false;
    inv = m.inverse();
    return inv.allFinite();
  };
  M inv;
  if (!invert(e, inv)) {
    out.singular = true;
    out.n_cond = 1e300;
    return out;
  }
  out.n_cond = condition_number<D>(e, inv);
  // A determinant that is only round-off (numerically singular E, e.g. all neighbours on one
  // line in 3D, where the cofactors vanish too) gives a finite but meaningless inverse of
  // moderate norm that would pass as well conditioned: |E E^-1 - I| > 1e-6 means a condition
  // number far above the threshold, so regularise.
  if ((e * inv - M::Identity()).norm() > 1e-6) out.n_cond = 1e300;
  if (out.n_cond >= kNCondThreshold) {
    out.regularised = true;
    double eps = 1.05 * e.trace() / (D * kNCondThreshold);
    for (int it = 0; it < 200 && out.n_cond >= kNCondThreshold; ++it, eps *= 1.2) {
      const M reg = e + eps * M::Identity();
      if (!invert(reg, inv)) continue;
      out.n_cond = condition_number<D>(reg, inv);
    }
  }
  out.B = from_matrix<D>(inv * scale);
  return out;
}

/// Face-closure error FCE_i = (1/D sum_a |sigma_a|) / (2 D l^(D-1)), sigma = 2 V B S with
/// S = sum_j W_ij (x_i - x_j) and l = sqrt(V tr E) (numerics.md 4.3).
template <int D>
double face_closure_error(const Sym3& B, const Vec3& S, const Sym3& E, double V) {
  const Vec3 sigma = sym_mul<D>(B, S);
  double sum = 0, trace = 0;
  for (int a = 0; a < D; ++a) {
    sum += std::abs(2 * V * sigma[a]);
    trace += E[a];
  }
  const double l = std::sqrt(std::max(V * trace, 0.0));
  if (!(l > 0)) return 0.0;
  return (sum / D) / (2 * D * std::pow(l, D - 1));
}

/// The effective face A_ij of the pair and how it was obtained.
struct Face {
  Vec3 A{0, 0, 0};        ///< points from i to j
  double area = 0;        ///< |A_ij|
  bool sph_like = false;  ///< fall-back face of numerics.md 4.4 (matrix face invalid)
};

/// A_ij = [w_i W_i B_i + w_j W_j B_j](x_j - x_i) (H15, numerics.md 4.4) with GIZMO's weights
/// for very different volumes; the SPH-like face -(w_i V_i W'_i + w_j V_j W'_j)(x_j - x_i)/r
/// if the matrix face points backwards, a matrix is singular or both are badly conditioned.
/// xji = x_j - x_i, r = |xji|; W_i = W(r, H_i), dW_i = dW/dr(r, H_i) (0 outside the support).
template <int D>
Face face_area(const Vec3& xji, double r, double V_i, double V_j, double W_i, double W_j,
               double dW_i, double dW_j, const Sym3& B_i, const Sym3& B_j, double n_cond_i,
               double n_cond_j) {
  double w_i = V_i, w_j = V_j;
  if (std::abs(V_i - V_j) / (D * std::min(V_i, V_j)) > 1.25 && V_i * W_i + V_j * W_j > 0)
    w_i = w_j = V_i * V_j * (W_i + W_j) / (V_i * W_i + V_j * W_j);
  Face f;
  const Vec3 bi = sym_mul<D>(B_i, xji);
  const Vec3 bj = sym_mul<D>(B_j, xji);
  double dot = 0;
  for (int a = 0; a < D; ++a) {
    f.A[a] = w_i * W_i * bi[a] + w_j * W_j * bj[a];
    dot += f.A[a] * xji[a];
  }
  const bool bad_cond =
      n_cond_i * n_cond_i + n_cond_j * n_cond_j > 1e12 + kNCondDanger * kNCondDanger;
  if (!(dot > 0) || bad_cond) {
    f.sph_like = true;
    const double s = -(w_i * V_i * dW_i + w_j * V_j * dW_j) / r;
    for (int a = 0; a < D; ++a) f.A[a] = s * xji[a];
  }
  double a2 = 0;
  for (int a = 0; a < D; ++a) a2 += f.A[a] * f.A[a];
  f.area = std::sqrt(a2);
  return f;
}

}  // namespace gadfly::hydro::mfm
