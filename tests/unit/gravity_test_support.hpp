// Helpers shared by the gravity unit tests (test_gravity.cpp, test_ewald.cpp, test_treepm.cpp):
// test particle sets, their split over the ranks, tree forces gathered by ID, error percentiles,
// and an Ewald sum written independently of gravity/ewald.hpp.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "gadfly/base/threads.hpp"
#include "gadfly/gravity/ewald.hpp"
#include "gadfly/gravity/gravity_tree.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace gravity_test {

using gadfly::ParticleId;
using gadfly::Vec3;
using gadfly::gravity::EwaldCorrection;
using gadfly::gravity::Opening;
using gadfly::gravity::TreeSettings;
using gadfly::mpi::Communicator;

struct Body {
  Vec3 pos;
  double mass;
  ParticleId id;
};

// Plummer (1911) sphere, M = a = 1, radii from the inverted mass profile, truncated at 10 a.
inline std::vector<Body> plummer(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Body> b(n);
  const double xmax = std::pow(10.0, 3) / std::pow(101.0, 1.5);  // M(<10 a) / M
  for (int i = 0; i < n; ++i) {
    const double X = u(rng) * xmax;
    const double r = 1.0 / std::sqrt(std::pow(X, -2.0 / 3.0) - 1.0);
    const double ct = 2 * u(rng) - 1, ph = 2 * M_PI * u(rng), st = std::sqrt(1 - ct * ct);
    b[i] = {{r * st * std::cos(ph), r * st * std::sin(ph), r * ct}, 1.0 / n, ParticleId(i + 1)};
  }
  return b;
}

// Four Plummer clumps of scale 1e-3 .. 0.3 in a uniform unit cube background: central density
// over background density > 1e4 (checked by the test).
inline std::vector<Body> clustered(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Body> b;
  const double scales[4] = {1e-3, 1e-2, 0.05, 0.3};
  const int n_bg = n / 5, n_clump = (n - n_bg) / 4;
  for (int i = 0; i < n_bg; ++i)
    b.push_back({{u(rng), u(rng), u(rng)}, 1.0 / n, ParticleId(b.size() + 1)});
  for (int c = 0; c < 4; ++c) {
    const Vec3 centre{0.2 + 0.6 * u(rng), 0.2 + 0.6 * u(rng), 0.2 + 0.6 * u(rng)};
    for (int i = 0; i < n_clump; ++i) {
      const double X = u(rng) * 0.99;
      const double r = scales[c] / std::sqrt(std::pow(X, -2.0 / 3.0) - 1.0);
      const double ct = 2 * u(rng) - 1, ph = 2 * M_PI * u(rng), st = std::sqrt(1 - ct * ct);
      b.push_back({{centre[0] + r * st * std::cos(ph), centre[1] + r * st * std::sin(ph),
                    centre[2] + r * ct},
                   1.0 / n,
                   ParticleId(b.size() + 1)});
    }
  }
  return b;
}

// Keep this rank's share: 0 all on rank 0, 1 interleaved by index, 2 slabs in x.
inline gadfly::particles::ParticleStore share(const Communicator& comm,
                                              const std::vector<Body>& all, int how) {
  std::vector<double> xs;
  for (const Body& b : all) xs.push_back(b.pos[0]);
  std::sort(xs.begin(), xs.end());
  std::vector<const Body*> mine;
  for (std::size_t i = 0; i < all.size(); ++i) {
    int r = 0;
    if (how == 1) r = int(i % comm.size());
    if (how == 2)
      r = int((std::lower_bound(xs.begin(), xs.end(), all[i].pos[0]) - xs.begin()) * comm.size() /
              xs.size());
    if (r == comm.rank()) mine.push_back(&all[i]);
  }
  gadfly::particles::ParticleStore p;
  p.resize(mine.size(), 0);
  for (std::size_t k = 0; k < mine.size(); ++k) {
    p.pos[k] = mine[k]->pos;
    p.mass[k] = mine[k]->mass;
    p.id[k] = mine[k]->id;
    p.type[k] = 1;
  }
  return p;
}

struct Force {
  Vec3 acc;
  double pot;
};

// The store's accelerations and potentials by ID, gathered on every rank.
inline std::map<ParticleId, Force> gathered_forces(const Communicator& comm,
                                                   const gadfly::particles::ParticleStore& p) {
  struct Rec {
    ParticleId id;
    Force f;
  };
  std::vector<Rec> mine;
  for (std::size_t i = 0; i < p.size(); ++i)
    mine.push_back({p.id[i], {p.acc_grav[i], p.potential[i]}});
  std::map<ParticleId, Force> out;
  for (const Rec& r : comm.allgatherv(mine)) out[r.id] = r.f;
  return out;
}

// Forces by ID, gathered on every rank.
inline std::map<ParticleId, Force> tree_forces(const Communicator& comm,
                                               const std::vector<Body>& all, int how, double h,
                                               const TreeSettings& s,
                                               gadfly::gravity::GravityStats* stats = nullptr) {
  auto p = share(comm, all, how);
  std::vector<std::size_t> targets(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) targets[i] = i;
  const std::vector<double> hs(p.size(), h);
  std::vector<double> a_old(p.size(), 0.0);
  // GADGET: the first computation is geometric; the relative criterion then uses its |a|.
  TreeSettings geo = s;
  geo.opening = Opening::Geometric;
  gadfly::gravity::compute_tree_gravity(comm, p, hs, a_old, targets, geo);
  if (s.opening == Opening::Relative) {
    for (std::size_t i = 0; i < p.size(); ++i)
      a_old[i] =
          std::sqrt(p.acc_grav[i][0] * p.acc_grav[i][0] + p.acc_grav[i][1] * p.acc_grav[i][1] +
                    p.acc_grav[i][2] * p.acc_grav[i][2]);
    const auto st = gadfly::gravity::compute_tree_gravity(comm, p, hs, a_old, targets, s);
    if (stats) *stats = st;
  }
  return gathered_forces(comm, p);
}

inline double norm(const Vec3& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

// Median and 99th percentile of |a_tree - a_direct| / |a_direct|.
inline std::pair<double, double> errors(const std::map<ParticleId, Force>& tree,
                                        const std::map<ParticleId, Force>& ref) {
  std::vector<double> e;
  for (const auto& [id, f] : ref) {
    const Force& t = tree.at(id);
    e.push_back(norm({t.acc[0] - f.acc[0], t.acc[1] - f.acc[1], t.acc[2] - f.acc[2]}) /
                norm(f.acc));
  }
  std::sort(e.begin(), e.end());
  return {e[e.size() / 2], e[std::size_t(0.99 * (e.size() - 1))]};
}

// Periodic force and potential at offset (x, y, z) of a unit mass in the unit cube, the mean
// density removed (Hernquist, Bouchet & Suto 1991 eq. 2.14 with alpha = 2.5): images with
// |n|^2 <= 12 (erfc(2.5 * 2.6) < 1e-19 beyond) and modes |h|^2 <= 16 (exp(-k^2 / 4 alpha^2) <
// 1e-11 beyond).
inline EwaldCorrection ewald_sum(double x, double y, double z) {
  const double alpha = 2.5;
  EwaldCorrection e;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j)
      for (int k = -3; k <= 3; ++k) {
        if (i * i + j * j + k * k > 12) continue;
        const double d[3] = {x - i, y - j, z - k};
        const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (r == 0) continue;
        const double g = (std::erfc(alpha * r) +
                          2 * alpha * r / std::sqrt(M_PI) * std::exp(-alpha * alpha * r * r)) /
                         (r * r * r);
        e.fx -= g * d[0];
        e.fy -= g * d[1];
        e.fz -= g * d[2];
        e.pot -= std::erfc(alpha * r) / r;
      }
  for (int i = -4; i <= 4; ++i)
    for (int j = -4; j <= 4; ++j)
      for (int k = -4; k <= 4; ++k) {
        const int h2 = i * i + j * j + k * k;
        if (h2 == 0 || h2 > 16) continue;
        const double kv[3] = {2 * M_PI * i, 2 * M_PI * j, 2 * M_PI * k};
        const double k2 = 4 * M_PI * M_PI * h2;
        const double a = 4 * M_PI / k2 * std::exp(-k2 / (4 * alpha * alpha));
        const double phase = kv[0] * x + kv[1] * y + kv[2] * z;
        e.fx -= a * kv[0] * std::sin(phase);
        e.fy -= a * kv[1] * std::sin(phase);
        e.fz -= a * kv[2] * std::sin(phase);
        e.pot -= a * std::cos(phase);
      }
  e.pot += M_PI / (alpha * alpha);
  return e;
}

// Forces (G = 1, no softening) at every `stride`-th body of a periodic set in the unit cube
// from the Ewald sum, the targets shared out over the ranks and summed.
inline std::map<ParticleId, Force> ewald_direct(const Communicator& comm,
                                                const std::vector<Body>& all, std::size_t stride) {
  std::vector<std::size_t> targets;
  for (std::size_t i = 0; i < all.size(); i += stride) targets.push_back(i);
  std::vector<double> sums(4 * targets.size(), 0.0);
  for (std::size_t t = std::size_t(comm.rank()); t < targets.size(); t += comm.size()) {
    const Body& b = all[targets[t]];
    for (const Body& s : all) {
      if (s.id == b.id) {
        // The particle's own images and the background: the limit r -> 0 of phi + 1 / r.
        sums[4 * t + 3] += s.mass * (ewald_sum(1e-7, 0, 0).pot + 1e7);
        continue;
      }
      const EwaldCorrection e =
          ewald_sum(b.pos[0] - s.pos[0], b.pos[1] - s.pos[1], b.pos[2] - s.pos[2]);
      sums[4 * t] += s.mass * e.fx;
      sums[4 * t + 1] += s.mass * e.fy;
      sums[4 * t + 2] += s.mass * e.fz;
      sums[4 * t + 3] += s.mass * e.pot;
    }
  }
  comm.allreduce(sums.data(), int(sums.size()), gadfly::mpi::Op::Sum);
  std::map<ParticleId, Force> out;
  for (std::size_t t = 0; t < targets.size(); ++t)
    out[all[targets[t]].id] = {{sums[4 * t], sums[4 * t + 1], sums[4 * t + 2]}, sums[4 * t + 3]};
  return out;
}

// Uniform random bodies in the unit cube.
inline std::vector<Body> random_cube(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Body> b(n);
  for (int i = 0; i < n; ++i) b[i] = {{u(rng), u(rng), u(rng)}, 1.0 / n, ParticleId(i + 1)};
  return b;
}

// The clustered set (contrast > 1e4) wrapped into the unit cube.
inline std::vector<Body> clustered_cube(int n, unsigned seed) {
  std::vector<Body> b = clustered(n, seed);
  for (Body& x : b)
    for (int a = 0; a < 3; ++a) x.pos[a] -= std::floor(x.pos[a]);
  return b;
}

// Largest relative difference between two force sets by ID: of the accelerations, and of the
// potentials too if asked.
inline double largest_difference(const std::map<ParticleId, Force>& ref,
                                 const std::map<ParticleId, Force>& other, bool potentials) {
  double worst = 0;
  for (const auto& [id, f] : ref) {
    const Force& g = other.at(id);
    worst = std::max(
        worst, norm({g.acc[0] - f.acc[0], g.acc[1] - f.acc[1], g.acc[2] - f.acc[2]}) / norm(f.acc));
    if (potentials) worst = std::max(worst, std::fabs(g.pot - f.pot) / std::fabs(f.pot));
  }
  return worst;
}

// n^3 bodies of total mass 1 on the cell centres of the unit cube, IDs 1.. in (i, j, k) order.
inline std::vector<Body> unit_lattice(int n) {
  std::vector<Body> b;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        b.push_back({{(i + 0.5) / n, (j + 0.5) / n, (k + 0.5) / n},
                     1.0 / (n * n * n),
                     ParticleId(b.size() + 1)});
  return b;
}

// How many threads a parallel region gets when t are asked for (a build without OpenMP,
// OMP_DYNAMIC or a thread limit give fewer); leaves the count at t. Tests that compare thread
// counts skip when they would compare one thread with itself.
inline int threads_granted(int t) {
  gadfly::threads::set_count(t);
  int got = 1;
#pragma omp parallel
  {
#pragma omp single
    got = gadfly::threads::team_size();
  }
  return got;
}

// Equal forces and potentials, bit for bit, for every ID of `ref`.
inline void expect_bitwise_equal(const std::map<ParticleId, Force>& ref,
                                 const std::map<ParticleId, Force>& got, const char* what) {
  ASSERT_EQ(got.size(), ref.size()) << what;
  for (const auto& [id, f] : ref) {
    const Force& g = got.at(id);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(g.acc[k], f.acc[k]) << what << ", ID " << id;
    ASSERT_EQ(g.pot, f.pot) << what << ", ID " << id;
  }
}

}  // namespace gravity_test
