// TreePM in a periodic cube (numerics.md 6.3): the PM mesh alone on a plane wave against its
// analytic long-range force, and tree (short range) + PM against the Ewald sum of
// gravity_test_support.hpp (independent of both) on random and clustered sets, a lattice that
// feels no force, and rank independence; the slab FFT on threads. Runs on 1, 2 and 3 ranks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "gadfly/gravity/gravity_tree.hpp"
#include "gadfly/gravity/pm.hpp"
#include "gadfly/mpi/slab_fft.hpp"
// The short-range table is private to src/gravity/; its test reads the header directly.
#include "../../src/gravity/interactions.hpp"
#include "gravity_test_support.hpp"

namespace {

using gadfly::gravity::PmMesh;
using namespace gravity_test;

// Tree short range + PM long range (G = 1, no softening) at every body, gathered by ID: a
// geometric first pass, then the relative criterion with |a| of the total, as a run does.
std::map<ParticleId, Force> treepm_forces(const Communicator& comm, const std::vector<Body>& all,
                                          int how, int grid, Opening opening = Opening::Relative,
                                          double asmth = 1.25, double rcut = 7.0) {
  auto p = share(comm, all, how);
  PmMesh pm(comm, {0, 0, 0}, 1.0, grid, asmth);
  std::vector<Vec3> acc_pm;
  std::vector<double> pot_pm;
  pm.compute(comm, p, 1.0, acc_pm, pot_pm);
  TreeSettings s;
  s.box = 1.0;
  s.pm_split = pm.split_scale();
  s.pm_cut = rcut;
  std::vector<std::size_t> targets(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) targets[i] = i;
  const std::vector<double> hs(p.size(), 0.0);
  std::vector<double> a_old(p.size(), 0.0);
  TreeSettings geo = s;
  geo.opening = Opening::Geometric;
  gadfly::gravity::compute_tree_gravity(comm, p, hs, a_old, targets, geo);
  if (opening == Opening::Relative) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      Vec3 a;
      for (int k = 0; k < 3; ++k) a[k] = p.acc_grav[i][k] + acc_pm[i][k];
      a_old[i] = norm(a);
    }
    gadfly::gravity::compute_tree_gravity(comm, p, hs, a_old, targets, s);
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int k = 0; k < 3; ++k) p.acc_grav[i][k] += acc_pm[i][k];
    p.potential[i] += pot_pm[i];
  }
  return gathered_forces(comm, p);
}

TEST(PmMesh, SingleDensityModeGivesItsLongRangeForce) {
  // Particles whose masses carry one density mode, rho = rho0 (1 + A cos k x): the force is
  // -4 pi G rho0 A sin(k x) / k, the long-range part that times exp(-k^2 r_s^2) (the Gaussian
  // split). In y and z a 16^2 lattice, whose aliases lie at k = 2 pi 16, where
  // exp(-k^2 r_s^2) < 1e-6; in x all 4096 particles have their own position, 128 per mesh
  // cell, so that their offsets from the mesh points sample the cell evenly (CIC's
  // deconvolution is exact on that average: a lattice on the mesh points would be
  // over-corrected by 1 - sinc^4(k dx / 2) = 6e-3).
  const Communicator comm;
  const int n = 16, grid = 32;
  const double k = 2 * M_PI, A = 0.3;
  std::vector<Body> set;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < n; ++l) {
        const double x = ((i * n + j) * n + l + 0.5) / (n * n * n);
        set.push_back({{x, (j + 0.5) / n, (l + 0.5) / n},
                       (1 + A * std::cos(k * x)) / (n * n * n),
                       ParticleId(set.size() + 1)});
      }
  auto p = share(comm, set, 2);
  PmMesh pm(comm, {0, 0, 0}, 1.0, grid, 1.25);
  std::vector<Vec3> acc;
  std::vector<double> pot;
  pm.compute(comm, p, 1.0, acc, pot);
  const double rs = pm.split_scale();
  const double amplitude = 4 * M_PI * A / k * std::exp(-k * k * rs * rs);  // G = rho0 = 1
  double worst = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double x = p.pos[i][0];
    worst = std::max({worst, std::abs(acc[i][0] + amplitude * std::sin(k * x)), std::abs(acc[i][1]),
                      std::abs(acc[i][2])});
  }
  worst = comm.max(worst);
  std::printf("PM alone, one density mode: worst error %.2e of the long-range amplitude\n",
              worst / amplitude);
  // CIC interpolation of the mesh force to a particle at offset t in its cell errs by
  // (k dx)^2 t (1 - t) / 2 (the deconvolution corrects only the mean): at most (k dx)^2 / 8 =
  // 4.8e-3 for dx = 1 / 32 (measured 3.4e-3); the 4-point difference adds (k dx)^4 / 30 = 5e-5.
  const double kdx = k / grid;
  EXPECT_LT(worst, (kdx * kdx / 8 + 1e-4) * amplitude);
}

// Threads (issue 14): the mesh deposit gives each thread a block of x-planes and each point its
// contributions in store order, the k-space and interpolation loops touch their own modes and
// particles, and the gravity tree's build and walk are the serial ones: 1, 2 and 3 threads give
// the same forces and potentials bit for bit, PM alone and TreePM. 13,000 particles: more than
// 4096 per rank on 1-3 ranks, so the tree's sort runs on the threads too.
TEST(TreePm, ForcesDoNotDependOnTheThreadCount) {
  if (threads_granted(3) < 3) {
    gadfly::threads::set_count(1);
    GTEST_SKIP() << "fewer than 3 threads in a parallel region";
  }
  const Communicator comm;
  const auto set = clustered_cube(13000, 12);
  std::vector<std::vector<Vec3>> acc(3);
  std::vector<std::vector<double>> pot(3);
  std::vector<std::map<ParticleId, Force>> total(3);
  for (int t = 1; t <= 3; ++t) {
    gadfly::threads::set_count(t);
    auto p = share(comm, set, 2);
    PmMesh pm(comm, {0, 0, 0}, 1.0, 32, 1.25);
    pm.compute(comm, p, 1.0, acc[t - 1], pot[t - 1]);
    total[t - 1] = treepm_forces(comm, set, 2, 32);
  }
  gadfly::threads::set_count(1);
  for (int t = 1; t < 3; ++t) {
    ASSERT_EQ(acc[t].size(), acc[0].size());
    for (std::size_t i = 0; i < acc[0].size(); ++i) {
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(acc[t][i][k], acc[0][i][k]) << "PM, thread count " << t + 1;
      ASSERT_EQ(pot[t][i], pot[0][i]) << "PM, thread count " << t + 1;
    }
    expect_bitwise_equal(total[0], total[t], "TreePM");
  }
}

// The slab FFT runs on FFTW's threads: its modes and its round trip must not depend on their
// number (FFTW does not promise it), and the round trip must give n^3 times the mesh back.
TEST(SlabFft, TransformsDoNotDependOnTheThreadCount) {
  if (threads_granted(3) < 3) {
    gadfly::threads::set_count(1);
    GTEST_SKIP() << "fewer than 3 threads in a parallel region";
  }
  const Communicator comm;
  for (const int n : {48, 64}) {
    std::vector<std::vector<std::complex<double>>> modes(3);
    std::vector<std::vector<double>> back(3);
    double worst = 0;  // round trip against n^3 times the input
    for (int t = 1; t <= 3; ++t) {
      gadfly::threads::set_count(t);
      gadfly::mpi::SlabFft3d fft(comm, n);
      auto value = [&](int x, int y, int z) {  // a smooth field plus a deterministic hash
        return std::sin(0.3 * x + 0.7 * y) + std::cos(0.11 * z * x) +
               double((x * 7919 + y * 104729 + z * 1299709) % 1000) * 1e-3;
      };
      for (int lx = 0; lx < fft.nx(); ++lx)
        for (int y = 0; y < n; ++y)
          for (int z = 0; z < n; ++z) fft.real(lx, y, z) = value(fft.x0() + lx, y, z);
      fft.forward();
      for (int lx = 0; lx < fft.nx(); ++lx)
        for (int y = 0; y < n; ++y)
          for (int kz = 0; kz <= n / 2; ++kz) modes[t - 1].push_back(fft.mode(lx, y, kz));
      fft.backward();
      const double n3 = double(n) * n * n;
      for (int lx = 0; lx < fft.nx(); ++lx)
        for (int y = 0; y < n; ++y)
          for (int z = 0; z < n; ++z) {
            back[t - 1].push_back(fft.real(lx, y, z));
            worst = std::max(worst, std::abs(fft.real(lx, y, z) / n3 - value(fft.x0() + lx, y, z)));
          }
    }
    gadfly::threads::set_count(1);
    // Round-off of two transforms of n^3 values of order 1: a few ulps times log2(n^3).
    EXPECT_LT(worst, 1e-12) << "n = " << n;
    for (int t = 1; t < 3; ++t) {
      ASSERT_EQ(modes[t].size(), modes[0].size());
      for (std::size_t k = 0; k < modes[0].size(); ++k)
        ASSERT_EQ(modes[t][k], modes[0][k]) << "n = " << n << ", threads " << t + 1;
      ASSERT_EQ(back[t], back[0]) << "n = " << n << ", threads " << t + 1;
    }
  }
}

TEST(TreePm, LatticeFeelsNoForce) {
  const Communicator comm;
  const int n = 8;
  const std::vector<Body> lattice = unit_lattice(n);
  const double typical = (1.0 / (n * n * n)) * n * n;  // one neighbour at the spacing
  auto largest = [&](double rcut) {
    double worst = 0;
    for (const auto& [id, x] : treepm_forces(comm, lattice, 2, 32, Opening::Relative, 1.25, rcut))
      worst = std::max(worst, norm(x.acc));
    std::printf("TreePM lattice, RCUT %g: largest force %.2e of a neighbour's\n", rcut,
                worst / typical);
    return worst;
  };
  EXPECT_LT(largest(7.0), 1e-6 * typical);  // issue 12, at GADGET-4's RCUT
  // RCUT acts: at GADGET-2's 4.5 the short-range force left out at the cut is 1.7 % of
  // Newton's, and the tree's cells cut the sphere unevenly about each particle.
  EXPECT_GT(largest(4.5), 1e-3 * typical);
}

// Median and 99th percentile of TreePM's force error against the Ewald sum at every 20th body.
std::pair<double, double> treepm_errors(const std::vector<Body>& set,
                                        const std::map<ParticleId, Force>& ref, const char* name,
                                        int grid, double asmth, Opening o = Opening::Relative) {
  const Communicator comm;
  const auto f = treepm_forces(comm, set, 1, grid, o, asmth);
  std::map<ParticleId, Force> sub;
  for (const auto& [id, x] : ref) sub[id] = f.at(id);
  const auto e = errors(sub, ref);
  std::printf("TreePM %s, PMGRID %d, ASMTH %g, %s: median %.2e, 99th percentile %.2e\n", name, grid,
              asmth, o == Opening::Relative ? "ErrTolForceAcc 0.0025" : "ErrTolTheta 0.7", e.first,
              e.second);
  return e;
}

// GADGET-4's split (ASMTH 1.25, RCUT 7): the mesh's CIC interpolation errs by up to ~(k dx)^2 / 8
// of the modes near k = 1 / r_s, 1-1.5 % of a pair's force at r = 2-4 r_s (measured pair by
// pair), so the 5e-3 at the 99th percentile is missed there: measured 3.8e-2 on the
// random set (whose net forces are small remainders of cancelling pulls) and 9.8e-3 on the
// clustered one (PMGRID 32 for 2000 particles). Asserted here: those figures with 30 % margin.
// ASMTH 3 moves the split to where the mesh is accurate and meets 5e-3 on both.
TEST(TreePm, RandomSetMatchesTheEwaldSum) {
  const auto set = random_cube(2000, 11);
  const auto ref = ewald_direct(Communicator(), set, 20);
  EXPECT_LT(treepm_errors(set, ref, "random", 32, 1.25).second, 5e-2);
  const auto [median, p99] = treepm_errors(set, ref, "random", 64, 3.0);
  EXPECT_LT(p99, 5e-3);  // issue 12
  EXPECT_LT(median, 1e-3);
}

TEST(TreePm, ClusteredSetMatchesTheEwaldSum) {
  const auto set = clustered_cube(2000, 12);
  const auto ref = ewald_direct(Communicator(), set, 20);
  EXPECT_LT(treepm_errors(set, ref, "clustered", 32, 1.25).second, 1.3e-2);
  EXPECT_LT(treepm_errors(set, ref, "clustered", 32, 1.25, Opening::Geometric).second, 1.5e-2);
  const auto [median, p99] = treepm_errors(set, ref, "clustered", 64, 3.0);
  EXPECT_LT(p99, 5e-3);  // issue 12
  EXPECT_LT(median, 1e-3);
}

// The potential: Ewald's, background term included (pm.cpp). Without it TreePM's potential
// sits 4 pi G rho_bar r_s^2 below Ewald's at every particle (0.11 and 0.028 at PMGRID 32 and 64,
// ASMTH 3, G = M = L = 1); the per-particle errors (of the force's order, ~1e-4 of max |phi| =
// 204) average out over the 100 test particles, so the mean difference measures the constant:
// asserted below a tenth of the term (measured: see the printed figures).
TEST(TreePm, PotentialIsEwalds) {
  const auto set = clustered_cube(2000, 12);
  const auto ref = ewald_direct(Communicator(), set, 20);
  for (const auto& [grid, asmth] : {std::pair{32, 3.0}, std::pair{64, 3.0}}) {
    const auto f = treepm_forces(Communicator(), set, 1, grid, Opening::Relative, asmth);
    double mean = 0, worst = 0, scale = 0;
    for (const auto& [id, x] : ref) {
      mean += (f.at(id).pot - x.pot) / double(ref.size());
      worst = std::max(worst, std::abs(f.at(id).pot - x.pot));
      scale = std::max(scale, std::abs(x.pot));
    }
    const double r_s = asmth / grid, term = 4 * M_PI * r_s * r_s;
    std::printf(
        "TreePM clustered, PMGRID %d, ASMTH %g: potential off Ewald's by %.2e on average "
        "(%.2e of the background term), %.2e of max |phi| at most\n",
        grid, asmth, mean, mean / term, worst / scale);
    EXPECT_LT(std::abs(mean), 0.1 * term) << "PMGRID " << grid;
    EXPECT_LT(worst, 1e-3 * scale) << "PMGRID " << grid;
  }
}

TEST(TreePm, ForcesDoNotDependOnHowParticlesAreSplit) {
  const Communicator comm;
  const auto set = clustered_cube(3000, 13);
  const auto ref = treepm_forces(comm, set, 0, 32);
  for (int how : {1, 2}) {
    // The tree is rank-independent (gravity_tree.hpp); the mesh's deposit sums its ranks'
    // contributions in another order: round-off, far below 1e-10.
    EXPECT_LT(largest_difference(ref, treepm_forces(comm, set, how, 32), false), 1e-10)
        << "split " << how;
  }
}

}  // namespace

// The tabulated short-range factors against libm's erfc and exp (interactions.hpp): linear
// interpolation on 4096 intervals of u in [0, 6] is good to du^2 / 8 max |f''| = 5e-7; asserted
// 1e-6 (absolute for erfc and A, which are 1 at r = 0; B in units of its value at r = 0).
TEST(TreePm, ShortRangeTableMatchesErfcAndExp) {
  const double r_s = 0.37;
  const gadfly::gravity::detail::ShortRangeTable table(r_s);
  const double b0 = gadfly::gravity::detail::ShortRangeKernel::exact(1e-12, r_s).B;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(1e-6, 1.0);
  double worst = 0;
  for (int k = 0; k < 100000; ++k) {
    const double r = 12.0 * r_s * u(rng);  // u = r / 2 r_s up to 6
    const auto t = table.at(r);
    const auto e = gadfly::gravity::detail::ShortRangeKernel::exact(r, r_s);
    worst =
        std::max({worst, std::abs(t.g - e.g) * r, std::abs(t.A - e.A), std::abs(t.B - e.B) / b0});
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(worst, 0.0);  // a table, not the functions themselves
  const auto beyond = table.at(12.5 * r_s);
  EXPECT_EQ(beyond.A, 0.0);
  EXPECT_EQ(beyond.g, 0.0);
  EXPECT_EQ(beyond.B, 0.0);
}
