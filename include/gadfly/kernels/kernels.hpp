/// @file kernels.hpp  SPH/MFM kernels: cubic spline M4 and Wendland C2/C4/C6 in 1D/2D/3D.
///
/// Conventions (numerics.md 1.1): H is the compact support radius, q = r/H,
///   W(r,H) = C_D/H^D w(q),  dW/dr = C_D/H^(D+1) w'(q),  dW/dH = -C_D/H^(D+1) [D w(q) + q w'(q)],
/// w(q) = 0 for q >= 1 and int W d^Dx = 1. A kernel type K provides kDim, kNorm (C_D), kName,
/// kGamma (gamma_K = H/(2 sigma_W), numerics.md 1.2) and eval(q, w, dw), which evaluates w and
/// w' together (one branch, Horner form). The C_D/H^D factors are applied once per particle by
/// the caller (ScaledKernel below), not per pair.
#pragma once

#include <cmath>
#include <type_traits>

#include "gadfly/build_config.hpp"

namespace gadfly::kernels {

inline constexpr double kPi = 3.14159265358979323846;

/// Volume of the unit D-ball V_D (numerics.md 0.2): 2, pi, 4 pi/3.
template <int Dim>
inline constexpr double kUnitBallVolume = Dim == 1   ? 2.0
                                          : Dim == 2 ? kPi
                                                     : 4.0 * kPi / 3.0;

/// Cubic spline M4 (numerics.md 1.1): w = 1 - 6q^2 + 6q^3 (q < 1/2), 2(1-q)^3 (1/2 <= q < 1).
template <int Dim>
struct CubicSpline {
  static_assert(Dim >= 1 && Dim <= 3, "Dim must be 1, 2 or 3");
  static constexpr int kDim = Dim;
  static constexpr const char* kName = "cubic spline M4";
  static constexpr double kNorm = Dim == 1 ? 4.0 / 3.0 : Dim == 2 ? 40.0 / (7.0 * kPi) : 8.0 / kPi;
  // gamma_K: sqrt(3), 1.778002, sqrt(10/3) (numerics.md 1.2; recomputed from sigma_W).
  static constexpr double kGamma = Dim == 1   ? 1.7320508075688772
                                   : Dim == 2 ? 1.7780017780026670
                                              : 1.8257418583505538;

  /// w(q) and w'(q) for q >= 0 (both zero for q >= 1).
  static inline void eval(double q, double& w, double& dw) {
    if (q < 0.5) {
      w = 1.0 + q * q * (-6.0 + 6.0 * q);
      dw = q * (-12.0 + 18.0 * q);
    } else if (q < 1.0) {
      const double t = 1.0 - q;
      w = 2.0 * t * t * t;
      dw = -6.0 * t * t;
    } else {
      w = 0.0;
      dw = 0.0;
    }
  }
};

/// Wendland C2 (numerics.md 1.1): (1-q)^4 (1+4q) in 2D/3D, (1-q)^3 (1+3q) in 1D.
template <int Dim>
struct WendlandC2 {
  static_assert(Dim >= 1 && Dim <= 3, "Dim must be 1, 2 or 3");
  static constexpr int kDim = Dim;
  static constexpr const char* kName = "Wendland C2";
  static constexpr double kNorm = Dim == 1 ? 5.0 / 4.0 : Dim == 2 ? 7.0 / kPi : 21.0 / (2.0 * kPi);
  // gamma_K: sqrt(21/8), sqrt(18/5), sqrt(15/4).
  static constexpr double kGamma = Dim == 1   ? 1.6201851746019650
                                   : Dim == 2 ? 1.8973665961010275
                                              : 1.9364916731037085;

  /// w(q) and w'(q) for q >= 0 (both zero for q >= 1).
  static inline void eval(double q, double& w, double& dw) {
    if (q < 1.0) {
      const double t = 1.0 - q;
      const double t2 = t * t;
      if constexpr (Dim == 1) {
        w = t2 * t * (1.0 + 3.0 * q);
        dw = -12.0 * q * t2;
      } else {
        w = t2 * t2 * (1.0 + 4.0 * q);
        dw = -20.0 * q * t2 * t;
      }
    } else {
      w = 0.0;
      dw = 0.0;
    }
  }
};

/// Wendland C4 (numerics.md 1.1): (1-q)^6 (1+6q+35q^2/3) in 2D/3D, (1-q)^5 (1+5q+8q^2) in 1D.
template <int Dim>
struct WendlandC4 {
  static_assert(Dim >= 1 && Dim <= 3, "Dim must be 1, 2 or 3");
  static constexpr int kDim = Dim;
  static constexpr const char* kName = "Wendland C4";
  static constexpr double kNorm = Dim == 1 ? 1.5 : Dim == 2 ? 9.0 / kPi : 495.0 / (32.0 * kPi);
  // gamma_K: sqrt(15/4), 2.171241, sqrt(39/8).
  static constexpr double kGamma = Dim == 1   ? 1.9364916731037085
                                   : Dim == 2 ? 2.1712405933672376
                                              : 2.2079402165819620;

  /// w(q) and w'(q) for q >= 0 (both zero for q >= 1).
  static inline void eval(double q, double& w, double& dw) {
    if (q < 1.0) {
      const double t = 1.0 - q;
      const double t2 = t * t;
      const double t4 = t2 * t2;
      if constexpr (Dim == 1) {
        w = t4 * t * (1.0 + q * (5.0 + 8.0 * q));
        dw = -14.0 * q * t4 * (1.0 + 4.0 * q);
      } else {
        const double t5 = t4 * t;
        w = t5 * t * (1.0 + q * (6.0 + (35.0 / 3.0) * q));
        dw = (-56.0 / 3.0) * q * t5 * (1.0 + 5.0 * q);
      }
    } else {
      w = 0.0;
      dw = 0.0;
    }
  }
};

/// Wendland C6 (numerics.md 1.1): (1-q)^8 (1+8q+25q^2+32q^3) in 2D/3D,
/// (1-q)^7 (1+7q+19q^2+21q^3) in 1D.
template <int Dim>
struct WendlandC6 {
  static_assert(Dim >= 1 && Dim <= 3, "Dim must be 1, 2 or 3");
  static constexpr int kDim = Dim;
  static constexpr const char* kName = "Wendland C6";
  static constexpr double kNorm = Dim == 1   ? 55.0 / 32.0
                                  : Dim == 2 ? 78.0 / (7.0 * kPi)
                                             : 1365.0 / (64.0 * kPi);
  // gamma_K: sqrt(39/8), 2.415229, sqrt(6).
  static constexpr double kGamma = Dim == 1   ? 2.2079402165819620
                                   : Dim == 2 ? 2.4152294576982400
                                              : 2.4494897427831781;

  /// w(q) and w'(q) for q >= 0 (both zero for q >= 1).
  static inline void eval(double q, double& w, double& dw) {
    if (q < 1.0) {
      const double t = 1.0 - q;
      const double t2 = t * t;
      const double t6 = t2 * t2 * t2;
      if constexpr (Dim == 1) {
        w = t6 * t * (1.0 + q * (7.0 + q * (19.0 + 21.0 * q)));
        dw = -6.0 * q * t6 * (3.0 + q * (18.0 + 35.0 * q));
      } else {
        const double t7 = t6 * t;
        w = t7 * t * (1.0 + q * (8.0 + q * (25.0 + 32.0 * q)));
        dw = -22.0 * q * t7 * (1.0 + q * (7.0 + 16.0 * q));
      }
    } else {
      w = 0.0;
      dw = 0.0;
    }
  }
};

namespace detail {
template <config::KernelKind Kind, int Dim>
struct SelectKernel;
template <int Dim>
struct SelectKernel<config::KernelKind::Cubic, Dim> {
  using type = CubicSpline<Dim>;
};
template <int Dim>
struct SelectKernel<config::KernelKind::WendlandC2, Dim> {
  using type = WendlandC2<Dim>;
};
template <int Dim>
struct SelectKernel<config::KernelKind::WendlandC4, Dim> {
  using type = WendlandC4<Dim>;
};
template <int Dim>
struct SelectKernel<config::KernelKind::WendlandC6, Dim> {
  using type = WendlandC6<Dim>;
};

/// x^D for D = 1, 2, 3 without pow().
template <int Dim>
inline double ipow(double x) {
  if constexpr (Dim == 1) return x;
  if constexpr (Dim == 2) return x * x;
  if constexpr (Dim == 3) return x * x * x;
}
}  // namespace detail

/// The kernel chosen at compile time (GADFLY_KERNEL -> config::kKernel) in dimension Dim.
template <int Dim = config::kDim>
using DefaultKernel = typename detail::SelectKernel<config::kKernel, Dim>::type;

/// Kernel K at a fixed support radius H, with 1/H, C_D/H^D and C_D/H^(D+1) precomputed once per
/// particle (numerics.md 1.1, "Implementation"), for use inside neighbour loops.
template <class K>
struct ScaledKernel {
  static constexpr int kDim = K::kDim;
  double H;      ///< support radius
  double inv_H;  ///< 1/H
  double norm;   ///< C_D / H^D
  double dnorm;  ///< C_D / H^(D+1)

  /// Precompute the factors for support radius H > 0.
  explicit ScaledKernel(double H_) : H(H_), inv_H(1.0 / H_) {
    norm = K::kNorm * detail::ipow<kDim>(inv_H);
    dnorm = norm * inv_H;
  }
  /// W(r,H) and dW/dr(r,H).
  inline void eval(double r, double& W, double& dWdr) const {
    double w, dw;
    K::eval(r * inv_H, w, dw);
    W = norm * w;
    dWdr = dnorm * dw;
  }
  /// W(r,H), dW/dr and dW/dH = -C_D/H^(D+1) [D w + q w'] (numerics.md 1.1).
  inline void eval(double r, double& W, double& dWdr, double& dWdH) const {
    double w, dw;
    const double q = r * inv_H;
    K::eval(q, w, dw);
    W = norm * w;
    dWdr = dnorm * dw;
    dWdH = -dnorm * (kDim * w + q * dw);
  }
};

/// W(r,H) = C_D/H^D w(r/H) (numerics.md 1.1).
template <class K>
inline double kernel_W(double r, double H) {
  double W, dWdr;
  ScaledKernel<K>(H).eval(r, W, dWdr);
  return W;
}

/// dW/dr(r,H) = C_D/H^(D+1) w'(r/H) (numerics.md 1.1); <= 0.
template <class K>
inline double kernel_dWdr(double r, double H) {
  double W, dWdr;
  ScaledKernel<K>(H).eval(r, W, dWdr);
  return dWdr;
}

/// dW/dH(r,H) = -C_D/H^(D+1) [D w(q) + q w'(q)] (numerics.md 1.1).
template <class K>
inline double kernel_dWdH(double r, double H) {
  double W, dWdr, dWdH;
  ScaledKernel<K>(H).eval(r, W, dWdr, dWdH);
  return dWdH;
}

/// Self contribution W(0,H) = C_D/H^D.
template <class K>
inline double kernel_W0(double H) {
  return K::kNorm / detail::ipow<K::kDim>(H);
}

/// Effective neighbour number N = V_D (H/dx)^D of a uniform medium of spacing dx
/// (numerics.md 1.2).
template <int Dim>
inline double neighbour_number(double H, double dx) {
  return kUnitBallVolume<Dim> * detail::ipow<Dim>(H / dx);
}

/// Support radius H with V_D (H/dx)^D = N (inverse of neighbour_number).
template <int Dim>
inline double support_for_neighbours(double N, double dx) {
  return dx * std::pow(N / kUnitBallVolume<Dim>, 1.0 / Dim);
}

/// Resolution parameter eta = H/(gamma_K dx) for N neighbours (numerics.md 1.2, SWIFT's eta).
template <class K>
inline double eta_for_neighbours(double N) {
  return std::pow(N / kUnitBallVolume<K::kDim>, 1.0 / K::kDim) / K::kGamma;
}

/// Neighbour number N = V_D (gamma_K eta)^D for resolution parameter eta (numerics.md 1.2).
template <class K>
inline double neighbours_for_eta(double eta) {
  return kUnitBallVolume<K::kDim> * detail::ipow<K::kDim>(K::kGamma * eta);
}

/// Recommended effective neighbour number of kernel K in Dim dimensions (numerics.md 1.2): the
/// SPH value, or the MFM one when mfm is true (GIZMO's choices; SPH needs more neighbours to
/// keep the kernel-gradient error down on anisotropic particle arrangements).
template <class K>
constexpr double recommended_neighbours(bool mfm) {
  constexpr int D = K::kDim;
  if constexpr (std::is_same_v<K, CubicSpline<D>>) {
    return D == 3 ? (mfm ? 32 : 48) : D == 2 ? (mfm ? 16 : 20) : 4;
  } else if constexpr (std::is_same_v<K, WendlandC2<D>>) {
    return D == 3 ? (mfm ? 58 : 100) : D == 2 ? (mfm ? 20 : 32) : 5;
  } else if constexpr (std::is_same_v<K, WendlandC4<D>>) {
    return D == 3 ? (mfm ? 100 : 200) : D == 2 ? (mfm ? 32 : 50) : 6;
  } else {
    return D == 3 ? 295 : D == 2 ? (mfm ? 64 : 100) : 8;
  }
}

}  // namespace gadfly::kernels
