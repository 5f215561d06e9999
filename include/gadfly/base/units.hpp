/// @file units.hpp  Internal unit system (GADGET conventions; DESIGN.md section 5).
#pragma once

namespace gadfly {

/// Internal units from the three GADGET unit parameters; G follows unless imposed.
struct UnitSystem {
  double length_cm = 3.085678e21;  ///< UnitLength_in_cm (kpc/h)
  double mass_g = 1.989e43;        ///< UnitMass_in_g (1e10 Msun/h)
  double velocity_cm_s = 1e5;      ///< UnitVelocity_in_cm_per_s (km/s)
  double gravity_internal = 0;     ///< G in internal units

  /// Time unit in seconds (length / velocity).
  double time_s() const { return length_cm / velocity_cm_s; }
  /// Time unit in Gyr.
  double time_gyr() const { return time_s() / 3.15576e16; }
  /// Build from the parameters; G from CODATA 2018 unless g_internal > 0.
  static UnitSystem from(double length_cm, double mass_g, double velocity_cm_s, double g_internal);
};

inline constexpr double kGravityCgs = 6.6743e-8;          ///< CODATA 2018, cm^3 g^-1 s^-2
inline constexpr double kBoltzmannCgs = 1.380649e-16;     ///< CODATA 2018, erg / K
inline constexpr double kProtonMassCgs = 1.67262192e-24;  ///< CODATA 2018, g
inline constexpr double kHydrogenMassFraction = 0.76;     ///< primordial X (GADGET-4)

/// Mean molecular weight of primordial gas (GADGET-4's init.cc and begrun.cc): fully ionised
/// 4 / (8 - 5 (1 - X)), neutral 4 / (1 + 3 X).
inline double primordial_mean_molecular_weight(bool ionised) {
  constexpr double x = kHydrogenMassFraction;
  return ionised ? 4.0 / (8.0 - 5.0 * (1.0 - x)) : 4.0 / (1.0 + 3.0 * x);
}

/// Specific internal energy in internal units of an ideal gas at temperature t_kelvin:
/// u = k T / ((gamma - 1) mu m_p), divided by the unit of specific energy (velocity^2).
inline double specific_energy_of_temperature(const UnitSystem& units, double t_kelvin, double gamma,
                                             double mu) {
  const double u_cgs = kBoltzmannCgs * t_kelvin / ((gamma - 1.0) * mu * kProtonMassCgs);
  return u_cgs / (units.velocity_cm_s * units.velocity_cm_s);
}

inline UnitSystem UnitSystem::from(double length_cm, double mass_g, double velocity_cm_s,
                                   double g_internal) {
  UnitSystem u;
  u.length_cm = length_cm;
  u.mass_g = mass_g;
  u.velocity_cm_s = velocity_cm_s;
  const double t = length_cm / velocity_cm_s;
  u.gravity_internal = g_internal > 0
                           ? g_internal
                           : kGravityCgs * mass_g * t * t / (length_cm * length_cm * length_cm);
  return u;
}

}  // namespace gadfly
