// Tree gravity against direct summation (written here, independent of the tree) on a Plummer
// sphere and on a clustered set with a density contrast above 1e4, for the relative and the
// geometric opening criteria; and rank independence: the same particles split over the ranks
// in three ways (all on rank 0 = the one-rank tree, interleaved, slabs) give the same forces to
// round-off; and a tree refreshed after the particles drifted (GravityTree::refresh): as accurate
// as a new one, and as rank independent. Runs on 1, 2 and 3 ranks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "gadfly/gravity/gravity_tree.hpp"
#include "gadfly/gravity/softening.hpp"
#include "gravity_test_support.hpp"

namespace {

using namespace gravity_test;

// Direct summation over all bodies at every 10th body, with the spline softening of
// numerics.md 6.1 written out here.
std::map<ParticleId, Force> direct(const std::vector<Body>& all, double h) {
  std::map<ParticleId, Force> out;
  for (std::size_t i = 0; i < all.size(); i += 10) {
    Force f{{0, 0, 0}, 0};
    for (const Body& b : all) {
      if (b.id == all[i].id) continue;
      Vec3 x;
      double r2 = 0;
      for (int a = 0; a < 3; ++a) x[a] = all[i].pos[a] - b.pos[a], r2 += x[a] * x[a];
      const double r = std::sqrt(r2), q = r / h;
      double g, w;
      if (q >= 1) {
        g = 1 / (r2 * r);
        w = -1 / r;
      } else if (q < 0.5) {
        g = (32.0 / 3 - 192.0 / 5 * q * q + 32 * q * q * q) / (h * h * h);
        w = (16.0 / 3 * q * q - 48.0 / 5 * std::pow(q, 4) + 32.0 / 5 * std::pow(q, 5) - 14.0 / 5) /
            h;
      } else {
        g = (64.0 / 3 - 48 * q + 192.0 / 5 * q * q - 32.0 / 3 * q * q * q - 1 / (15 * q * q * q)) /
            (h * h * h);
        w = (1 / (15 * q) + 32.0 / 3 * q * q - 16 * q * q * q + 48.0 / 5 * std::pow(q, 4) -
             32.0 / 15 * std::pow(q, 5) - 16.0 / 5) /
            h;
      }
      for (int a = 0; a < 3; ++a) f.acc[a] -= b.mass * g * x[a];
      f.pot += b.mass * w;
    }
    out[all[i].id] = f;
  }
  return out;
}

// Forces by ID from a GravityTree built at the positions of `all` and refreshed at those of
// `moved` (same bodies, drifted), the walk's |a_old| from a geometric pass on the built tree.
std::map<ParticleId, Force> refreshed_forces(const Communicator& comm, const std::vector<Body>& all,
                                             const std::vector<Body>& moved, int how, double h,
                                             const TreeSettings& s) {
  auto p = share(comm, all, how);
  std::vector<std::size_t> targets(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) targets[i] = i;
  const std::vector<double> hs(p.size(), h);
  std::vector<double> a_old(p.size(), 0.0);
  gadfly::gravity::GravityTree tree;
  tree.build(comm, p, hs, nullptr, s);
  TreeSettings geo = s;
  geo.opening = Opening::Geometric;
  tree.compute(comm, p, hs, a_old, targets, geo);
  for (std::size_t i = 0; i < p.size(); ++i) {
    a_old[i] = norm(p.acc_grav[i]);
    p.pos[i] = moved[p.id[i] - 1].pos;  // ids are 1 + index
  }
  tree.refresh(p, hs, nullptr);
  tree.compute(comm, p, hs, a_old, targets, s);
  return gathered_forces(comm, p);
}

// The bodies displaced by independent Gaussian steps of rms `step` per axis.
std::vector<Body> drifted(std::vector<Body> b, double step, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, step);
  for (Body& x : b)
    for (int a = 0; a < 3; ++a) x.pos[a] += g(rng);
  return b;
}

TEST(GravityTree, SofteningMatchesNewtonOutsideSupportAndPlummerAtZero) {
  double f, p;
  gadfly::gravity::softened_pair(4.0, 1.0, f, p);  // r = 2 > h
  EXPECT_DOUBLE_EQ(f, 1.0 / 8);
  EXPECT_DOUBLE_EQ(p, -0.5);
  // Continuity at u = 1/2 and u = 1 (the two polynomial pieces of numerics.md 6.1).
  double f1, p1, f2, p2;
  gadfly::gravity::softened_pair(std::pow(0.5 - 1e-12, 2), 1.0, f1, p1);
  gadfly::gravity::softened_pair(std::pow(0.5 + 1e-12, 2), 1.0, f2, p2);
  EXPECT_NEAR(f1, f2, 1e-9);
  EXPECT_NEAR(p1, p2, 1e-9);
  gadfly::gravity::softened_pair(std::pow(1 - 1e-12, 2), 1.0, f1, p1);
  EXPECT_NEAR(f1, 1.0, 1e-9);
  EXPECT_NEAR(p1, -1.0, 1e-9);
  // phi(0) = -G m / eps with eps = h / 2.8.
  EXPECT_DOUBLE_EQ(gadfly::gravity::softened_potential_at_zero(2.8), -1.0);
}

TEST(GravityTree, PlummerRelativeCriterionMatchesDirectSum) {
  Communicator comm;
  const auto all = plummer(20000, 11);
  const double h = 2.8 * 0.01;
  TreeSettings s;  // ErrTolForceAcc 0.0025 with quadrupoles (the defaults)
  gadfly::gravity::GravityStats st;
  const auto tree = tree_forces(comm, all, 2, h, s, &st);
  const auto [median, p99] = errors(tree, direct(all, h));
  if (comm.rank() == 0)
    std::printf(
        "Plummer 2e4, ErrTolForceAcc 0.0025: median %.3g, 99%% %.3g, %.0f nodes + %.0f "
        "particles per target\n",
        median, p99, double(st.node_terms) / st.targets, double(st.particle_terms) / st.targets);
  // Issue 11 targets (GADGET-4 with quadrupoles on 2e4 particles: 6.2e-4 and 1.9e-3).
  EXPECT_LE(median, 1e-3);
  EXPECT_LE(p99, 3.2e-3);
}

TEST(GravityTree, PlummerGeometricCriterion) {
  Communicator comm;
  const auto all = plummer(20000, 12);
  const double h = 2.8 * 0.01;
  TreeSettings s;
  s.opening = Opening::Geometric;
  s.theta = 0.7;
  const auto [median, p99] = errors(tree_forces(comm, all, 1, h, s), direct(all, h));
  if (comm.rank() == 0)
    std::printf("Plummer, ErrTolTheta 0.7: median %.3g, 99%% %.3g\n", median, p99);
  EXPECT_LE(p99, 1e-2);  // issue 11: ErrTolTheta 0.7 within 1e-2
}

TEST(GravityTree, ClusteredSetRelativeCriterion) {
  Communicator comm;
  const auto all = clustered(20000, 13);
  const double h = 2.8 * 1e-5;
  // Density contrast: the innermost clump's half-mass density over the background density.
  const double n_clump = (20000 - 4000) / 4.0, r_half = 1e-3 * 1.305;
  const double contrast = (0.5 * n_clump / (4.0 / 3 * M_PI * std::pow(r_half, 3))) / 4000.0;
  EXPECT_GT(contrast, 1e4);
  TreeSettings s;
  const auto [median, p99] = errors(tree_forces(comm, all, 2, h, s), direct(all, h));
  if (comm.rank() == 0)
    std::printf("clustered (contrast %.2g): median %.3g, 99%% %.3g\n", contrast, median, p99);
  EXPECT_LE(median, 1e-3);
  EXPECT_LE(p99, 3.2e-3);
}

TEST(GravityTree, ForcesDoNotDependOnHowParticlesAreSplit) {
  Communicator comm;
  const auto all = clustered(6000, 14);
  const double h = 2.8 * 1e-4;
  TreeSettings s;
  const auto one = tree_forces(comm, all, 0, h, s);  // all on rank 0: the one-rank tree
  for (int how = 1; how <= 2; ++how) {
    // Same tree, same moments, same opening decisions: only the order of the final sums
    // differs (home rank, then the others), i.e. a few ulps of the sum of ~1e3 terms.
    EXPECT_LT(largest_difference(one, tree_forces(comm, all, how, h, s), true), 1e-12)
        << "split " << how;
  }
}

TEST(GravityTree, RefreshedAfterDriftMatchesDirectSum) {
  Communicator comm;
  const auto all = plummer(20000, 15);
  // Steps of rms 0.03 a per axis: half the mean spacing at the centre (n = 2e4, rho(0) = 0.24),
  // the drift between rebuilds of particles in the fastest bins; cells grow to hold them.
  const auto moved = drifted(all, 0.03, 16);
  const double h = 2.8 * 0.01;
  TreeSettings s;
  const auto ref = direct(moved, h);
  const auto [median, p99] = errors(refreshed_forces(comm, all, moved, 2, h, s), ref);
  const auto [median_new, p99_new] = errors(tree_forces(comm, moved, 2, h, s), ref);
  if (comm.rank() == 0)
    std::printf(
        "Plummer 2e4 drifted 0.03: refreshed tree median %.3g, 99%% %.3g; new tree %.3g, "
        "%.3g\n",
        median, p99, median_new, p99_new);
  // The targets hold for the refreshed tree as for a new one.
  EXPECT_LE(median, 1e-3);
  EXPECT_LE(p99, 3.2e-3);
}

TEST(GravityTree, BuildAndRefreshDoNotDependOnTheThreadCount) {
  // Threads (issue 14): the keys, the (key, ID) sort (20,000 bodies: more than the 4096 per rank
  // from which it runs on the threads) and the leaf moments of the build and of a refresh after
  // a drift; the forces of 2 and 3 threads are those of one, bit for bit.
  if (threads_granted(3) < 3) {
    gadfly::threads::set_count(1);
    GTEST_SKIP() << "fewer than 3 threads in a parallel region";
  }
  Communicator comm;
  const auto all = plummer(20000, 15);
  const auto moved = drifted(all, 0.03, 16);
  const double h = 2.8 * 0.01;
  TreeSettings s;
  std::map<ParticleId, Force> built[3], refreshed[3];
  for (int t = 1; t <= 3; ++t) {
    gadfly::threads::set_count(t);
    built[t - 1] = tree_forces(comm, all, 2, h, s);
    refreshed[t - 1] = refreshed_forces(comm, all, moved, 2, h, s);
  }
  gadfly::threads::set_count(1);
  for (int t = 1; t < 3; ++t) {
    expect_bitwise_equal(built[0], built[t], "built");
    expect_bitwise_equal(refreshed[0], refreshed[t], "refreshed");
  }
}

TEST(GravityTree, RebuiltOnItsTopologyAndRefreshedEqualsTheKeptTreeRefreshed) {
  // Restart files save a kept tree's topology; the resumed run rebuilds on it and refreshes,
  // where the uninterrupted run refreshes its kept tree: the forces must agree bit for bit.
  Communicator comm;
  const auto all = clustered(4000, 23);
  const auto moved = drifted(all, 0.02, 5);
  const double h = 2.8 * 1e-3;
  TreeSettings s;
  auto p = share(comm, all, 2);
  std::vector<std::size_t> targets(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) targets[i] = i;
  const std::vector<double> hs(p.size(), h), a_old(p.size(), 0.0);
  gadfly::gravity::GravityTree kept, rebuilt;
  kept.build(comm, p, hs, nullptr, s);
  const gadfly::gravity::TreeTopology topo = kept.topology();
  for (std::size_t i = 0; i < p.size(); ++i) p.pos[i] = moved[p.id[i] - 1].pos;
  rebuilt.rebuild(comm, p, hs, nullptr, s, topo);  // at the drifted positions, as on resuming
  kept.refresh(p, hs, nullptr);
  rebuilt.refresh(p, hs, nullptr);
  kept.compute(comm, p, hs, a_old, targets, s);
  const std::vector<gadfly::Vec3> acc = p.acc_grav;
  const std::vector<double> pot = p.potential;
  rebuilt.compute(comm, p, hs, a_old, targets, s);
  EXPECT_TRUE(acc == p.acc_grav);
  EXPECT_TRUE(pot == p.potential);
  // A tree built anew at the drifted positions gives other forces (so the test can fail).
  gadfly::gravity::GravityTree fresh;
  fresh.build(comm, p, hs, nullptr, s);
  fresh.compute(comm, p, hs, a_old, targets, s);
  EXPECT_TRUE(comm.any(acc != p.acc_grav));
}

TEST(GravityTree, RefreshWithoutDriftGivesTheBuildsForces) {
  Communicator comm;
  const auto all = clustered(6000, 17);
  const double h = 2.8 * 1e-4;
  TreeSettings s;
  const auto built = tree_forces(comm, all, 1, h, s);
  // Same moments, same cells (no particle left its cell): the same forces, up to the order of
  // the final sums as in ForcesDoNotDependOnHowParticlesAreSplit.
  EXPECT_LT(largest_difference(built, refreshed_forces(comm, all, all, 1, h, s), false), 1e-12);
}

TEST(GravityTree, RefreshedForcesDoNotDependOnHowParticlesAreSplit) {
  Communicator comm;
  const auto all = clustered(6000, 18);
  const auto moved = drifted(all, 2e-3, 19);  // beyond the small clumps' cells
  const double h = 2.8 * 1e-4;
  TreeSettings s;
  const auto one = refreshed_forces(comm, all, moved, 0, h, s);
  for (int how = 1; how <= 2; ++how) {
    // A refresh combines the same children in the same order whatever the split (round-off).
    EXPECT_LT(largest_difference(one, refreshed_forces(comm, all, moved, how, h, s), true), 1e-12)
        << "split " << how;
  }
}

}  // namespace
