// Unit tests: GIZMO's particle-level energy-entropy switch (EnergyEntropySwitch, numerics.md
// 4.11), the decision and the adiabat it gives a gas particle closing its step. The run books
// the result on either scheme's thermal variable as it books the energy floor
// (Simulation::set_synchronised_u); the free-fall regressions check the whole path.
#include <gtest/gtest.h>

#include <cmath>

#include "gadfly/base/types.hpp"
#include "gadfly/hydro/entropy_switch.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace {

using gadfly::Vec3;
namespace particles = gadfly::particles;

constexpr double kGamma = 5.0 / 3.0;

// One gas particle closing a step that began at rho_old with u_old and ends at rho = 2, where
// the energy equation gave u_new; returns the u the switch (on or off) gives it.
double closed_step_u(bool on, double u_old, double rho_old, double u_new, double g) {
  gadfly::hydro::EntropySwitch sw(on, kGamma);
  const double rho = 2;
  particles::ParticleStore p;
  p.with_rho_sync = true;
  p.resize(1, 1);
  p.mass[0] = 1e-4;
  p.rho[0] = rho;
  p.rho_sync[0] = rho_old;
  p.acc_grav[0] = Vec3{0, g, 0};
  const double u = on ? sw.apply(p, 0, u_old, u_new) : u_new;  // the run asks only when on
  if (on) {
    EXPECT_EQ(p.rho_sync[0], rho);  // the next step begins at this density
  }
  return u;
}

TEST(EntropySwitch, ColdGravityDominatedStepsFollowTheAdiabat) {
  // The threshold per unit mass, 0.01 |g| dx with dx = (m / rho)^(1/D), here g = 1 and rho = 2
  // (3.7e-4 in 3D). With u_old and u_new far below it the step's u is u_old (rho /
  // rho_old)^(2/3), whatever the energy equation said (here 5 u_old: heated by viscosity or
  // Riemann fluxes).
  const double thr = 0.01 * std::pow(1e-4 / 2, 1.0 / gadfly::kDim);
  const double u_old = 1e-3 * thr, heated = 5 * u_old;
  const double adiabat = u_old * std::pow(2.0, kGamma - 1);
  // Round-off: one pow, a few ulp.
  EXPECT_NEAR(closed_step_u(true, u_old, 1, heated, 1), adiabat, 1e-14 * adiabat);
  // Off (the default), no gravity, or a step that heated beyond the threshold (a real shock):
  // the energy equation's u stays.
  EXPECT_NEAR(closed_step_u(false, u_old, 1, heated, 1), heated, 1e-14 * heated);
  EXPECT_NEAR(closed_step_u(true, u_old, 1, heated, 0), heated, 1e-14 * heated);
  EXPECT_NEAR(closed_step_u(true, u_old, 1, 2 * thr, 1), 2 * thr, 1e-14 * thr);
  // A particle hot when its step began is judged by max(u_old / 2, u_new): with u_old / 2
  // above the threshold the switch stays off even though u_new is small.
  EXPECT_NEAR(closed_step_u(true, 4 * thr, 1, u_old, 1), u_old, 1e-14 * u_old);
  // The first closing (no step behind it, rho_sync unset) only records the density.
  EXPECT_NEAR(closed_step_u(true, u_old, 0, heated, 1), heated, 1e-14 * heated);
}

}  // namespace
