// Adaptive gas softening (Price & Monaghan 2007): with the kernel support H as the softening
// and H set by the number-density constraint V_D H^3 n(H) = N_ngb, the force with PM07's
// correction terms is the exact gradient of the softened potential energy
//   E = G/2 sum_i sum_{j != i} m_i m_j 1/2 [phi(r_ij, H_i) + phi(r_ij, H_j)].
// The test solves H by bisection and differentiates E numerically (both written here,
// independent of the code), and compares with the direct sum and the tree of the code, whose
// xi come from gravity::compute_adaptive_xi. Without the correction the force is measurably
// not the gradient (the test can fail). Unequal masses; runs on 1, 2 and 3 ranks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "gadfly/gravity/adaptive_softening.hpp"
#include "gadfly/gravity/gravity_tree.hpp"
#include "gadfly/gravity/softening.hpp"
#include "gadfly/kernels/kernels.hpp"

using gadfly::ParticleId;
using gadfly::Vec3;
using gadfly::mpi::Communicator;
using Kernel = gadfly::kernels::DefaultKernel<3>;

namespace {

constexpr double kNgb = 32;
constexpr double kG = 1.0;

struct Cloud {
  std::vector<Vec3> x;
  std::vector<double> m;
};

// A Plummer-like clump (a = 0.3) of n particles with masses uniform in [0.5, 1.5] / n.
Cloud clump(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Cloud c;
  while (int(c.x.size()) < n) {
    const double r = 0.3 / std::sqrt(std::pow(u(rng), -2.0 / 3.0) - 1.0);
    if (r > 1.5) continue;
    const double ct = 2 * u(rng) - 1, ph = 2 * M_PI * u(rng), st = std::sqrt(1 - ct * ct);
    c.x.push_back({r * st * std::cos(ph), r * st * std::sin(ph), r * ct});
    c.m.push_back((0.5 + u(rng)) / n);
  }
  return c;
}

double dist(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

// Neighbour number N_i(H) = V_3 H^3 sum_j W(r_ij, H), j = i included (numerics.md 2.1).
double neighbours(const Cloud& c, std::size_t i, double H) {
  double n = 0;
  for (std::size_t j = 0; j < c.x.size(); ++j) {
    const double r = dist(c.x[i], c.x[j]);
    if (r < H) n += gadfly::kernels::kernel_W<Kernel>(r, H);
  }
  return 4.0 / 3.0 * M_PI * H * H * H * n;
}

// H_i of the constraint N_i(H) = N_ngb, by bisection in ln H to round-off on [lo, hi].
double solve_h(const Cloud& c, std::size_t i, double lo = 1e-4, double hi = 10) {
  for (int it = 0; it < 200 && hi - lo > 1e-15 * lo; ++it) {
    const double mid = std::sqrt(lo * hi);
    (neighbours(c, i, mid) < kNgb ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The softened potential energy with symmetrised adaptive supports, after particle k moved:
// H is solved anew where particle k can reach (H0: the supports before it moved).
double energy(const Cloud& c, std::size_t k, const std::vector<double>& H0) {
  std::vector<double> H = H0;
  for (std::size_t i = 0; i < H.size(); ++i)
    if (dist(c.x[i], c.x[k]) < 1.5 * H0[i]) H[i] = solve_h(c, i, 0.8 * H0[i], 1.25 * H0[i]);
  double e = 0;
  for (std::size_t i = 0; i < H.size(); ++i)
    for (std::size_t j = 0; j < H.size(); ++j) {
      if (j == i) continue;
      const double r2 = std::pow(dist(c.x[i], c.x[j]), 2);
      double f, pi, pj;
      gadfly::gravity::softened_pair(r2, H[i], f, pi);
      gadfly::gravity::softened_pair(r2, H[j], f, pj);
      e += 0.5 * kG * c.m[i] * c.m[j] * 0.5 * (pi + pj);
    }
  return e;
}

// -dE/dx_k by a fourth-order central difference.
Vec3 energy_gradient_force(const Cloud& c, std::size_t k, const std::vector<double>& H0,
                           double step) {
  Vec3 f{0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    double e[4];
    const double offs[4] = {-2, -1, 1, 2};
    for (int s = 0; s < 4; ++s) {
      Cloud d = c;
      d.x[k][a] += offs[s] * step;
      e[s] = energy(d, k, H0);
    }
    f[a] = -(e[0] - 8 * e[1] + 8 * e[2] - e[3]) / (12 * step);
  }
  return f;
}

// This rank's share (interleaved by index) as gas with the H, f_i and N_i of the constraint.
gadfly::particles::ParticleStore gas_share(const Communicator& comm, const Cloud& c) {
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < c.x.size(); ++i)
    if (int(i % comm.size()) == comm.rank()) mine.push_back(i);
  gadfly::particles::ParticleStore p;
  p.resize(mine.size(), mine.size());
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const std::size_t i = mine[k];
    p.pos[k] = c.x[i];
    p.mass[k] = c.m[i];
    p.id[k] = ParticleId(i + 1);
    p.type[k] = 0;
    const double H = solve_h(c, i);
    double n = 0, dn = 0;
    for (std::size_t j = 0; j < c.x.size(); ++j) {
      const double r = dist(c.x[i], c.x[j]);
      if (r >= H) continue;
      n += gadfly::kernels::kernel_W<Kernel>(r, H);
      dn += gadfly::kernels::kernel_dWdH<Kernel>(r, H);
    }
    p.hsml[k] = H;
    p.num_ngb[k] = 4.0 / 3.0 * M_PI * H * H * H * n;
    p.omega[k] = 1.0 / (1.0 + H * dn / (3 * n));  // grad-h factor f_i (numerics.md 2.1)
  }
  return p;
}

struct Forces {
  std::vector<Vec3> direct, direct_uncorrected, tree;
  std::vector<ParticleId> id;
};

Forces code_forces(const Communicator& comm, const Cloud& c) {
  auto p = gas_share(comm, c);
  std::vector<std::size_t> targets(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) targets[i] = i;
  gadfly::gravity::compute_adaptive_xi(comm, gadfly::Box{}, p, targets, 0.0);
  std::vector<double> xi(p.grav_xi.begin(), p.grav_xi.end());
  Forces out;
  out.id = p.id;
  std::vector<double> pot;
  gadfly::gravity::direct_gravity(comm, p, p.hsml, targets, kG, out.direct, pot, &xi);
  const std::vector<double> zero(p.size(), 0.0);  // symmetrised kernels, no correction
  gadfly::gravity::direct_gravity(comm, p, p.hsml, targets, kG, out.direct_uncorrected, pot,
                                  &zero);
  gadfly::gravity::TreeSettings s;
  s.opening = gadfly::gravity::Opening::Geometric;
  s.theta = 0.3;
  std::vector<double> a_old(p.size(), 0.0);
  gadfly::gravity::compute_tree_gravity(comm, p, p.hsml, a_old, targets, s, &xi);
  out.tree = p.acc_grav;
  return out;
}

double norm(const Vec3& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}
double rel(const Vec3& a, const Vec3& b) {
  return norm({a[0] - b[0], a[1] - b[1], a[2] - b[2]}) / norm(b);
}

TEST(AdaptiveSoftening, ForceIsTheGradientOfTheEnergy) {
  Communicator comm;
  const Cloud c = clump(300, 21);
  const Forces f = code_forces(comm, c);
  std::vector<double> H0(c.x.size());
  for (std::size_t i = 0; i < H0.size(); ++i) H0[i] = solve_h(c, i);
  double worst = 0, worst_uncorrected = 0, worst_tree = 0, worst_gap = 0;
  for (std::size_t k = 0; k < f.id.size(); k += 12 / comm.size()) {
    const std::size_t i = std::size_t(f.id[k] - 1);
    const double m = c.m[i];
    const Vec3 grad = energy_gradient_force(c, i, H0, 1e-5);
    const Vec3 a{grad[0] / m, grad[1] / m, grad[2] / m};
    worst = std::max(worst, rel(f.direct[k], a));
    worst_uncorrected = std::max(worst_uncorrected, rel(f.direct_uncorrected[k], a));
    worst_tree = std::max(worst_tree, rel(f.tree[k], f.direct[k]));
  }
  worst_gap = worst_uncorrected;
  std::printf(
      "rank %d: |a - (-grad E / m)| / |a|: with PM07 terms %.2e, without %.2e; tree vs direct "
      "%.2e\n",
      comm.rank(), worst, worst_gap, worst_tree);
  // A fourth-order difference with step 1e-5 of E ~ 0.5 (round-off 1e-16 / 1e-5 relative):
  // agreement to ~1e-8, limited by the bisection of H and the difference.
  EXPECT_LT(worst, 1e-6);
  // The correction is a few per cent of the force at 32 neighbours: without it the force is
  // not the gradient, so this comparison can fail.
  EXPECT_GT(worst_uncorrected, 1e-3);
  // Geometric theta 0.3 with quadrupoles: within the tree's usual accuracy.
  EXPECT_LT(worst_tree, 1e-3);
}

TEST(AdaptiveSoftening, PairTermsConserveMomentum) {
  Communicator comm;
  const Cloud c = clump(300, 22);
  const Forces f = code_forces(comm, c);
  double p[3] = {0, 0, 0}, scale = 0;
  for (std::size_t k = 0; k < f.id.size(); ++k) {
    const double m = c.m[std::size_t(f.id[k] - 1)];
    for (int a = 0; a < 3; ++a) p[a] += m * f.direct[k][a];
    scale += m * norm(f.direct[k]);
  }
  comm.allreduce(p, 3, gadfly::mpi::Op::Sum);
  scale = comm.sum(scale);
  // Pairwise antisymmetric terms: the total force vanishes to the round-off of ~300^2 terms.
  EXPECT_LT(norm({p[0], p[1], p[2]}) / scale, 1e-13);
}

}  // namespace
