/// @file external.hpp  Static external gravitational fields, as scene options: a constant
/// acceleration (Rayleigh-Taylor, numerics.md 8.7) and the point-mass, Hernquist (1990) and
/// NFW (Navarro, Frenk & White 1997) potentials about a fixed centre (the static halo of
/// numerics.md 8.9). A run without one pays nothing: ExternalField::active() is false and the
/// run never calls it.
#pragma once

#include <cmath>

#include "gadfly/base/types.hpp"

namespace gadfly::gravity {

/// Kind of static potential (ExternalPotentialType).
enum class ExternalPotential { None = 0, PointMass = 1, Hernquist = 2, Nfw = 3 };

/// The external field of a run; G in internal units.
struct ExternalField {
  bool constant = false;  ///< ExternalAcceleration given
  Vec3 g{0, 0, 0};        ///< the constant acceleration
  ExternalPotential kind = ExternalPotential::None;
  Vec3 centre{0, 0, 0};
  double G = 1;
  double mass = 0;           ///< point mass M, Hernquist M, NFW M_200
  double scale_radius = 0;   ///< Hernquist a, NFW r_s
  double concentration = 0;  ///< NFW c = r_200 / r_s
  double softening = 0;      ///< point mass: Plummer eps

  /// Whether any external field acts.
  bool active() const { return constant || kind != ExternalPotential::None; }

  /// Add the field's acceleration at x to a and return its potential there (phi = -g . x for
  /// the constant part, zero at the origin).
  double add(const Vec3& x, Vec3& a) const {
    double phi = 0;
    if (constant) {
      for (int d = 0; d < 3; ++d) {
        a[d] += g[d];
        phi -= g[d] * x[d];
      }
    }
    if (kind == ExternalPotential::None) return phi;
    const Vec3 dx{x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]};
    const double r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
    const double r = std::sqrt(r2);
    double f = 0;  // a = -f dx
    switch (kind) {
      case ExternalPotential::PointMass: {
        // Plummer-softened point mass: phi = -G M / sqrt(r^2 + eps^2).
        const double s2 = r2 + softening * softening;
        const double s = std::sqrt(s2);
        phi -= G * mass / s;
        f = G * mass / (s2 * s);
        break;
      }
      case ExternalPotential::Hernquist:
        // Hernquist (1990) eq. 2, 3: phi = -G M / (r + a), M(<r) = M r^2 / (r + a)^2.
        phi -= G * mass / (r + scale_radius);
        f = G * mass / (r * (r + scale_radius) * (r + scale_radius));
        break;
      case ExternalPotential::Nfw: {
        // NFW: M(<r) = M_200 m(r/r_s) / m(c), m(x) = ln(1 + x) - x / (1 + x);
        // phi = -G M_200 / m(c) ln(1 + x) / r (numerics.md 8.9).
        const double mc = std::log1p(concentration) - concentration / (1 + concentration);
        const double xr = r / scale_radius;
        if (r > 0) {
          phi -= G * mass / mc * std::log1p(xr) / r;
          f = G * mass / mc * (std::log1p(xr) - xr / (1 + xr)) / (r2 * r);
        } else {
          phi -= G * mass / mc / scale_radius;
        }
        break;
      }
      case ExternalPotential::None:
        break;
    }
    if (r > 0)
      for (int d = 0; d < 3; ++d) a[d] -= f * dx[d];
    return phi;
  }
};

}  // namespace gadfly::gravity
