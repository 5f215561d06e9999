/// @file eos.hpp  The equation of state, in one place: an ideal gas P = (gamma - 1) rho u, and
/// the conversions between u, the entropic function A = P / rho^gamma (SPH's thermal variable,
/// numerics.md 3.1) and the pressure.
///
/// Every scheme keeps one "thermal variable" per particle (ParticleStore::thermal): A for SPH,
/// u for MFM. ThermalVariable names which, and the functions below convert it, so that the
/// drift prediction, the synchronisation, the energy statistics and the energy floor share one
/// formula each. The expressions keep the operation order the schemes always used, so results
/// are bitwise those of the former per-module copies.
#pragma once

#include <cmath>

namespace gadfly::hydro {

/// Which quantity a scheme evolves as its thermal variable.
enum class ThermalVariable { Entropy, InternalEnergy };

/// Ideal gas with adiabatic index gamma.
struct IdealGas {
  double gamma = 5.0 / 3.0;

  /// P = (gamma - 1) rho u.
  double pressure_from_u(double rho, double u) const { return (gamma - 1) * rho * u; }
  /// P = A rho^gamma.
  double pressure_from_entropy(double rho, double A) const { return A * std::pow(rho, gamma); }
  /// u = A rho^(gamma - 1) / (gamma - 1).
  double u_from_entropy(double rho, double A) const {
    const double gm1 = gamma - 1;
    return A * std::pow(rho, gm1) / gm1;
  }
  /// A = (gamma - 1) u / rho^(gamma - 1).
  double entropy_from_u(double rho, double u) const {
    return (gamma - 1) * u / std::pow(rho, gamma - 1);
  }
  /// Adiabatic sound speed c = sqrt(gamma P / rho).
  double sound_speed(double rho, double P) const { return std::sqrt(gamma * P / rho); }
  /// Sound speed from u alone, sqrt(gamma (gamma - 1) u).
  double sound_speed_from_u(double u) const { return std::sqrt(gamma * (gamma - 1) * u); }

  /// Pressure from the thermal variable of kind V.
  template <ThermalVariable V>
  double pressure(double rho, double thermal) const {
    if constexpr (V == ThermalVariable::Entropy) return pressure_from_entropy(rho, thermal);
    return pressure_from_u(rho, thermal);
  }
  /// Specific internal energy from the thermal variable of kind V.
  template <ThermalVariable V>
  double u_of(double rho, double thermal) const {
    if constexpr (V == ThermalVariable::Entropy) return u_from_entropy(rho, thermal);
    return thermal;
  }
  /// Change of the thermal variable of kind V that changes u by du at density rho.
  template <ThermalVariable V>
  double thermal_change_of_du(double rho, double du) const {
    if constexpr (V == ThermalVariable::Entropy) {
      const double gm1 = gamma - 1;
      return du * gm1 / std::pow(rho, gm1);
    }
    return du;
  }
};

}  // namespace gadfly::hydro
