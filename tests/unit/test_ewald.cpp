// Periodic tree gravity (Ewald, numerics.md 6.3) against an Ewald sum written here with its own
// splitting (alpha = 2.5 / L instead of the table's 2 / L, more images and modes): the table's
// correction, the Madelung constant of the cubic lattice, a lattice that feels no force, random
// and clustered periodic sets, and rank independence. Runs on 1, 2 and 3 ranks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "gadfly/gravity/ewald.hpp"
#include "gadfly/gravity/gravity_tree.hpp"
#include "gravity_test_support.hpp"

namespace {

using gadfly::gravity::EwaldCorrection;
using gadfly::gravity::EwaldTable;
using namespace gravity_test;

// The table of a cube of side 1 or 3, computed once per process (collective: every test runs
// on all ranks in the same order).
const EwaldTable& table_of_side(double side) {
  static const EwaldTable unit(Communicator(), 1.0), three(Communicator(), 3.0);
  return side == 1.0 ? unit : three;
}

TEST(EwaldTable, MadelungConstantOfTheCubicLattice) {
  const Communicator comm;
  // phi_corr(0) of a unit mass in a cube of side 3: +2.8372974795 / L, the Madelung constant
  // of the simple cubic lattice in a neutralising background (Nijboer & de Wette 1957); positive
  // because the periodic potential has zero mean over the cell and -1 / r is below it. The
  // table's sum is converged far below the 1e-8 allowed here; the test's own sum, taken at
  // r = 1e-7, carries an O(r^2) and a round-off error of ~1e-9.
  const EwaldTable& table = table_of_side(3.0);
  EXPECT_NEAR(table.self_potential() * 3.0, 2.8372974795, 1e-8);
  EXPECT_NEAR(ewald_sum(1e-7, 0, 0).pot + 1e7, 2.8372974795, 1e-7);
}

TEST(EwaldTable, NewtonPlusCorrectionMatchesTheEwaldSum) {
  const Communicator comm;
  const double L = 3.0;
  const EwaldTable& table = table_of_side(L);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  double worst_f = 0, worst_p = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double x = u(rng), y = u(rng), z = u(rng);
    const double r = std::sqrt(x * x + y * y + z * z);
    const EwaldCorrection c = table.at(x * L, y * L, z * L);
    const EwaldCorrection e = ewald_sum(x, y, z);
    // In units of G m / L^2 and G m / L: the table's f and phi of the unit cube, scaled.
    const double f[3] = {(c.fx * L * L - x / (r * r * r)), (c.fy * L * L - y / (r * r * r)),
                         (c.fz * L * L - z / (r * r * r))};
    worst_f =
        std::max({worst_f, std::abs(f[0] - e.fx), std::abs(f[1] - e.fy), std::abs(f[2] - e.fz)});
    worst_p = std::max(worst_p, std::abs(c.pot * L - 1 / r - e.pot));
  }
  // Trilinear interpolation on 64 cells per half side: error h^2 / 8 |f''| with h = 1 / 128 and
  // |f''| <= ~100 G m / L^4 at the far corner of the cell: ~1e-3 G m / L^2 at worst.
  EXPECT_LT(worst_f, 1e-3);
  EXPECT_LT(worst_p, 2e-4);  // h^2 / 8 |phi''| with |phi''| <= ~20 G m / L^3
  std::printf("table against the Ewald sum: worst force error %.2e G m / L^2, potential %.2e\n",
              worst_f, worst_p);
}

TreeSettings periodic(const EwaldTable& table) {
  TreeSettings s;
  s.ewald = &table;
  s.box = table.side();
  return s;
}

TEST(PeriodicTree, LatticeFeelsNoForce) {
  const Communicator comm;
  const EwaldTable& table = table_of_side(1.0);
  const int n = 8;
  const std::vector<Body> lattice = unit_lattice(n);
  // At the default criterion (relative, after a geometric first pass as in a run). With the
  // geometric one alone the accepted nodes are not symmetric about a particle and their
  // multipole errors, ~2 % of a neighbour's force at ErrTolTheta 0.7, do not cancel.
  const auto f = tree_forces(comm, lattice, 2, 0.0, periodic(table));
  double worst = 0;
  for (const auto& [id, x] : f) worst = std::max(worst, norm(x.acc));
  // Below 1e-6 of the force of one neighbour at the lattice spacing (issue 12): every offset
  // has its opposite, and the ties at L / 2 are exactly zero.
  const double typical = (1.0 / (n * n * n)) * n * n;
  EXPECT_LT(worst, 1e-6 * typical);
  // Every particle sees the same lattice, so the same potential (measured to 4e-14).
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (const auto& [id, x] : f) lo = std::min(lo, x.pot), hi = std::max(hi, x.pot);
  EXPECT_LT(hi - lo, 1e-10 * std::abs(lo));
  std::printf("lattice: largest force %.2e of a neighbour's, potential spread %.2e\n",
              worst / typical, (hi - lo) / std::abs(lo));
}

TEST(PeriodicTree, PlaneWaveGivesItsAnalyticForce) {
  // A lattice displaced by psi = s sin(k q) along x (no shell crossing: k s = 0.3 < 1): by
  // Gauss's law for planar sheets the acceleration is exactly 4 pi G rho psi along x and zero
  // across (rho = mean density). The sheets are lattices, whose field departs from a uniform
  // sheet's by ~exp(-2 pi dx / d) at distance dx for spacing d: with d half the sheets' least
  // distance (0.7 / 16) that is 1.5e-4 of a sheet's field.
  const Communicator comm;
  const int nx = 16, ny = 32;
  const double k = 2 * M_PI, s_amp = 0.3 / k;
  std::vector<Body> set;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int l = 0; l < ny; ++l) {
        const double q = (i + 0.5) / nx;
        set.push_back({{q + s_amp * std::sin(k * q), (j + 0.5) / ny, (l + 0.5) / ny},
                       1.0 / (nx * ny * ny),
                       ParticleId(set.size() + 1)});
      }
  const auto f = tree_forces(comm, set, 2, 0.0, periodic(table_of_side(1.0)));
  const double amplitude = 4 * M_PI * s_amp;  // G = rho = 1
  double worst = 0;
  for (const Body& b : set) {
    const double q = (double((b.id - 1) / (ny * ny)) + 0.5) / nx;
    const Force& x = f.at(b.id);
    worst = std::max({worst, std::abs(x.acc[0] - amplitude * std::sin(k * q)), std::abs(x.acc[1]),
                      std::abs(x.acc[2])});
  }
  std::printf("plane wave: worst force error %.2e of the amplitude\n", worst / amplitude);
  // The relative criterion's error per force (ErrTolForceAcc 0.0025 of |a|): 3e-3 of the
  // amplitude allows the table's ~1e-3 G m / L^2 per interaction as well.
  EXPECT_LT(worst, 3e-3 * amplitude);
}

void check_against_ewald_sum(const std::vector<Body>& set, const char* name, bool homogeneous) {
  const Communicator comm;
  const EwaldTable& table = table_of_side(1.0);
  const auto ref = ewald_direct(comm, set, 20);
  for (const Opening o : {Opening::Relative, Opening::Geometric}) {
    TreeSettings s = periodic(table);
    s.opening = o;
    const auto f = tree_forces(comm, set, 1, 0.0, s);
    std::map<ParticleId, Force> sub;
    for (const auto& [id, x] : ref) sub[id] = f.at(id);
    const auto [median, p99] = errors(sub, ref);
    double pot_err = 0;
    for (const auto& [id, x] : ref) pot_err = std::max(pot_err, std::abs(sub[id].pot - x.pot));
    std::printf("%s, %s: median %.2e, 99th percentile %.2e, worst potential error %.2e\n", name,
                o == Opening::Relative ? "ErrTolForceAcc 0.0025" : "ErrTolTheta 0.7", median, p99,
                pot_err);
    if (o == Opening::Relative) {
      // Issue 12: 99th percentile <= 5e-3 at the defaults; median as the open tree's target.
      EXPECT_LT(p99, 5e-3) << name;
      EXPECT_LT(median, 1e-3) << name;
      // The potential (units G M / L): the table's trilinear error ~1.2e-4 per interaction;
      // without the correction's second-moment term (interactions.hpp) it was 2.6e-4.
      if (homogeneous) {
        EXPECT_LT(pot_err, 2e-4) << name;
      }
    } else if (!homogeneous) {
      // ErrTolTheta 0.7: 1e-2, as for open boundaries (issue 11). In a homogeneous set the net
      // force is a small remainder of cancelling pulls, and a fixed opening angle does not
      // scale its error with it (measured 5.5e-2 here): GADGET's reason for the relative one.
      EXPECT_LT(p99, 1e-2) << name;
    }
  }
}

TEST(PeriodicTree, RandomSetMatchesTheEwaldSum) {
  check_against_ewald_sum(random_cube(2000, 11), "random", true);
}

TEST(PeriodicTree, ClusteredSetMatchesTheEwaldSum) {
  check_against_ewald_sum(clustered_cube(2000, 12), "clustered", false);
}

TEST(PeriodicTree, ForcesDoNotDependOnHowParticlesAreSplit) {
  const Communicator comm;
  const EwaldTable& table = table_of_side(1.0);
  const auto set = clustered_cube(3000, 13);
  const TreeSettings s = periodic(table);
  const auto ref = tree_forces(comm, set, 0, 0.0, s);
  for (int how : {1, 2}) {
    // The same tree and opening decisions whatever the split; only the order of the final
    // sums differs (gravity_tree.hpp).
    EXPECT_LT(largest_difference(ref, tree_forces(comm, set, how, 0.0, s), true), 1e-12)
        << "split " << how;
  }
}

}  // namespace
