/// @file units.hpp  Internal unit system (GADGET conventions; DESIGN.md section 5).
#pragma once

namespace gadfly {

/// Internal units from the three GADGET unit parameters; G follows unless imposed.
struct UnitSystem {
  double length_cm = 3.085678e21;    ///< UnitLength_in_cm (kpc/h)
  double mass_g = 1.989e43;          ///< UnitMass_in_g (1e10 Msun/h)
  double velocity_cm_s = 1e5;        ///< UnitVelocity_in_cm_per_s (km/s)
  double gravity_internal = 0;       ///< G in internal units

  /// Time unit in seconds (length / velocity).
  double time_s() const { return length_cm / velocity_cm_s; }
  /// Time unit in Gyr.
  double time_gyr() const { return time_s() / 3.15576e16; }
  /// Build from the parameters; G from CODATA 2018 unless g_internal > 0.
  static UnitSystem from(double length_cm, double mass_g, double velocity_cm_s,
                         double g_internal);
};

inline constexpr double kGravityCgs = 6.6743e-8;  ///< CODATA 2018, cm^3 g^-1 s^-2

inline UnitSystem UnitSystem::from(double length_cm, double mass_g, double velocity_cm_s,
                                   double g_internal) {
  UnitSystem u;
  u.length_cm = length_cm;
  u.mass_g = mass_g;
  u.velocity_cm_s = velocity_cm_s;
  const double t = length_cm / velocity_cm_s;
  u.gravity_internal =
      g_internal > 0 ? g_internal : kGravityCgs * mass_g * t * t / (length_cm * length_cm * length_cm);
  return u;
}

}  // namespace gadfly
