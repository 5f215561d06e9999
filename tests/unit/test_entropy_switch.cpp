// Unit tests: GIZMO's particle-level energy-entropy switch (EnergyEntropySwitch, numerics.md
// 4.11) as the SPH and MFM schemes apply it when a gas particle closes its step.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "gadfly/base/types.hpp"
#include "gadfly/hydro/mfm/mfm_hooks.hpp"
#include "gadfly/hydro/sph/sph_hooks.hpp"
#include "gadfly/params/parameters.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace {

using gadfly::Vec3;
namespace particles = gadfly::particles;

constexpr double kGamma = 5.0 / 3.0;

// One gas particle closing a step that began at rho_old with u_old and ends at rho = 2, at rest
// with nothing prepaid, where the energy equation gave u_new; returns the synchronised u that
// the scheme's synchronise() leaves, and checks that the evolved variable agrees with it.
template <class Scheme>
double closed_step_u(const std::string& extra, double u_old, double rho_old, double u_new,
                     double g) {
  const gadfly::params::ParseResult r = gadfly::params::parse_text(
      "InitCondFile ics.hdf5\nTimeBegin 0\nTimeMax 1\nTimeBetSnapshot 0.1\n" + extra, "run.param");
  EXPECT_TRUE(r.ok());
  Scheme scheme(r.params);
  const double rho = 2;
  particles::ParticleStore p;
  p.resize(1, 1);
  p.mass[0] = 1e-4;
  p.u[0] = u_old;
  p.rho[0] = rho;
  p.rho_sync[0] = rho_old;
  p.vel[0] = p.vel_pred[0] = p.prepaid_vel[0] = Vec3{0, 0, 0};
  p.prepaid_thermal[0] = 0;
  p.thermal[0] = Scheme::kThermal == gadfly::hydro::ThermalVariable::Entropy
                     ? scheme.eos().entropy_from_u(rho, u_new)
                     : u_new;
  p.acc_grav[0] = Vec3{0, g, 0};
  scheme.synchronise(p, 0);
  const double u = p.u[0];
  EXPECT_NEAR(scheme.eos().template u_of<Scheme::kThermal>(rho, p.thermal[0]), u, 1e-14 * u);
  EXPECT_NEAR(p.thermal[0], p.thermal_pred[0], 1e-15 * p.thermal[0]);  // nothing prepaid
  if (!extra.empty()) {
    EXPECT_EQ(p.rho_sync[0], rho);  // the next step begins at this density
  }
  return u;
}

template <class Scheme>
class EntropySwitchTest : public ::testing::Test {};
using Schemes = ::testing::Types<gadfly::hydro::sph::SphScheme, gadfly::hydro::mfm::MfmScheme>;
TYPED_TEST_SUITE(EntropySwitchTest, Schemes);

TYPED_TEST(EntropySwitchTest, ColdGravityDominatedStepsFollowTheAdiabat) {
  using S = TypeParam;
  const std::string on = "EnergyEntropySwitch 1\n";
  // The threshold per unit mass, 0.01 |g| dx with dx = (m / rho)^(1/D), here g = 1 and rho = 2
  // (3.7e-4 in 3D). With u_old and u_new far below it the step's u is u_old (rho /
  // rho_old)^(2/3), whatever the energy equation said (here 5 u_old: heated by viscosity or
  // Riemann fluxes); the SPH entropic function is that of the step's start.
  const double thr = 0.01 * std::pow(1e-4 / 2, 1.0 / gadfly::kDim);
  const double u_old = 1e-3 * thr, heated = 5 * u_old;
  const double adiabat = u_old * std::pow(2.0, kGamma - 1);
  // Round-off: one pow and (SPH) the u <-> A conversions, a few ulp.
  EXPECT_NEAR(closed_step_u<S>(on, u_old, 1, heated, 1), adiabat, 1e-14 * adiabat);
  // Off (the default), no gravity, or a step that heated beyond the threshold (a real shock):
  // the energy equation's u stays.
  EXPECT_NEAR(closed_step_u<S>("", u_old, 1, heated, 1), heated, 1e-14 * heated);
  EXPECT_NEAR(closed_step_u<S>(on, u_old, 1, heated, 0), heated, 1e-14 * heated);
  EXPECT_NEAR(closed_step_u<S>(on, u_old, 1, 2 * thr, 1), 2 * thr, 1e-14 * thr);
  // A particle hot when its step began is judged by max(u_old / 2, u_new): with u_old / 2
  // above the threshold the switch stays off even though u_new is small.
  EXPECT_NEAR(closed_step_u<S>(on, 4 * thr, 1, u_old, 1), u_old, 1e-14 * u_old);
  // The first closing (no step behind it, rho_sync unset) only records the density.
  EXPECT_NEAR(closed_step_u<S>(on, u_old, 0, heated, 1), heated, 1e-14 * heated);
}

}  // namespace
