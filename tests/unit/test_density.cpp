// Density loop: lattices in 1D/2D/3D for every kernel (exact density), perturbed and strongly
// clustered sets (h solver converges; sums equal a brute-force evaluation over the global set
// on 1, 2 and 3 ranks), velocity divergence of a linear field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "gadfly/domain/decomposition.hpp"
#include "gadfly/hydro/density_loop.hpp"
#include "gadfly/log/logger.hpp"

using namespace gadfly;

namespace {

struct Global {  // the same particle set on every rank
  std::vector<Vec3> pos, vel;
  std::vector<double> mass;
};

// Each rank takes every size-th particle, then the domain decomposition reshuffles them.
particles::ParticleStore distribute(const mpi::Communicator& comm, const Global& g,
                                    const Box& box) {
  particles::ParticleStore p;
  std::vector<std::size_t> mine;
  for (std::size_t i = comm.rank(); i < g.pos.size(); i += comm.size()) mine.push_back(i);
  p.resize(mine.size(), mine.size());
  for (std::size_t k = 0; k < mine.size(); ++k) {
    p.pos[k] = g.pos[mine[k]];
    p.vel[k] = g.vel[mine[k]];
    p.vel_pred[k] = g.vel[mine[k]];  // the density loop reads the current (predicted) velocity
    p.mass[k] = g.mass[mine[k]];
    p.id[k] = mine[k];
    p.type[k] = 0;
    p.hsml[k] = 0;
  }
  domain::Decomposition dec;
  dec.decompose(comm, box, p);
  return p;
}

template <int Dim>
Global lattice(int n, double side) {
  Global g;
  const double dx = side / n;
  const int nz = Dim > 2 ? n : 1, ny = Dim > 1 ? n : 1;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        Vec3 x{(i + 0.5) * dx, Dim > 1 ? (j + 0.5) * dx : 0.0, Dim > 2 ? (k + 0.5) * dx : 0.0};
        g.pos.push_back(x);
        g.vel.push_back({0, 0, 0});
        g.mass.push_back(std::pow(dx, Dim));  // rho = 1
      }
  return g;
}

template <int Dim, class Kernel>
hydro::DensityStats run(const mpi::Communicator& comm, particles::ParticleStore& p, const Box& box,
                        double ngb, double tol) {
  std::vector<std::size_t> active(p.n_gas());
  for (std::size_t i = 0; i < active.size(); ++i) active[i] = i;
  hydro::DensityOptions o;
  o.des_num_ngb = ngb;
  o.max_num_ngb_deviation = tol;
  o.guess_hsml = true;
  return hydro::compute_density_impl<Dim, Kernel>(comm, box, p, active, o);
}

// Largest relative density error on a lattice of unit density.
template <int Dim, class Kernel>
double lattice_error(double ngb, int n) {
  mpi::Communicator comm;
  const Box box = Box::periodic_box({1, 1, 1}, Dim);
  particles::ParticleStore p = distribute(comm, lattice<Dim>(n, 1.0), box);
  run<Dim, Kernel>(comm, p, box, ngb, hydro::default_ngb_tolerance(ngb));
  double err = 0;
  for (std::size_t i = 0; i < p.n_gas(); ++i) err = std::max(err, std::fabs(p.rho[i] - 1.0));
  err = comm.max(err);
  if (std::getenv("GADFLY_TEST_VERBOSE") && comm.is_root())
    std::printf("lattice %dD %s N=%g: max |rho - 1| = %.3e\n", Dim, Kernel::kName, ngb, err);
  return err;
}

}  // namespace

// Lattice densities. Each tolerance is the measured lattice discretisation error of the kernel
// at that neighbour number (GADFLY_TEST_VERBOSE=1 prints it), rounded up; a bug in the sums or
// in H shows as O(1) errors. Wendland C2 at N=100 overestimates by the self-contribution bias of
// Dehnen & Aly (2012, eq. 18): 0.0294 (N/100)^-0.977 x C_D V_D / N = 0.41% (measured 0.37%).
TEST(Density, LatticeIsExact3D) {
  EXPECT_LT((lattice_error<3, kernels::CubicSpline<3>>(32, 16)), 1e-3);    // measured 9.1e-4
  EXPECT_LT((lattice_error<3, kernels::WendlandC2<3>>(100, 16)), 4.5e-3);  // measured 3.7e-3
  EXPECT_LT((lattice_error<3, kernels::WendlandC6<3>>(295, 16)), 3e-4);    // measured 1.6e-4
}

TEST(Density, LatticeIsExact2D) {
  EXPECT_LT((lattice_error<2, kernels::CubicSpline<2>>(16, 48)), 2e-3);  // measured 1.4e-3
  EXPECT_LT((lattice_error<2, kernels::WendlandC4<2>>(50, 48)), 1e-3);   // measured 4.3e-4
}

TEST(Density, LatticeIsExact1D) {
  EXPECT_LT((lattice_error<1, kernels::CubicSpline<1>>(4, 128)), 1e-5);  // measured 3.2e-7
  EXPECT_LT((lattice_error<1, kernels::WendlandC6<1>>(8, 128)), 2e-4);   // measured 8.9e-5
}

// Perturbed (glass-like) and clustered sets: every particle converges to N_t within the
// relaxed tolerance of numerics.md 2.2 item 5 (at most 0.25 N_t), and the density equals a
// brute-force sum over the global set at the final H (round-off: 1e-12 relative).
TEST(Density, PerturbedAndClusteredMatchBruteForce) {
  mpi::Communicator comm;
  const Box box = Box::periodic_box({1, 1, 1}, 3);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> gauss(0, 1);
  for (int kind = 0; kind < 2; ++kind) {
    Global g;
    if (kind == 0) {
      g = lattice<3>(12, 1.0);
      for (auto& x : g.pos)
        for (int d = 0; d < 3; ++d) x[d] = std::fmod(x[d] + 0.3 / 12 * u(rng) + 1.0, 1.0);
    } else {
      // Three Gaussian clumps of widths 0.01-0.05 plus a uniform background: a contrast of ~1e4.
      const Vec3 c[3] = {{0.3, 0.3, 0.3}, {0.7, 0.6, 0.4}, {0.5, 0.9, 0.8}};
      const double s[3] = {0.01, 0.03, 0.05};
      for (int k = 0; k < 1800; ++k) {
        Vec3 x;
        for (int d = 0; d < 3; ++d) {
          double v = k < 1500 ? c[k % 3][d] + s[k % 3] * gauss(rng) : 0.5 + 0.5 * u(rng);
          x[d] = v - std::floor(v);
        }
        g.pos.push_back(x);
        g.mass.push_back(1.0 / 1800);
      }
    }
    for (std::size_t i = 0; i < g.pos.size(); ++i) g.vel.push_back({u(rng), u(rng), u(rng)});
    if (g.mass.size() != g.pos.size()) g.mass.assign(g.pos.size(), 1.0 / g.pos.size());
    particles::ParticleStore p = distribute(comm, g, box);
    auto st = run<3, kernels::CubicSpline<3>>(comm, p, box, 32, 0.05);
    EXPECT_LT(st.iterations, 60) << "kind " << kind;
    const tree::PeriodicWrap w(box);
    double worst = 0, worst_n = 0;
    for (std::size_t i = 0; i < p.n_gas(); ++i) {
      double rho = 0;
      for (std::size_t j = 0; j < g.pos.size(); ++j) {
        double r2 = 0;
        for (int d = 0; d < 3; ++d) {
          const double dd = w.wrap(p.pos[i][d] - g.pos[j][d], d);
          r2 += dd * dd;
        }
        rho += g.mass[j] * kernels::kernel_W<kernels::CubicSpline<3>>(std::sqrt(r2), p.hsml[i]);
      }
      worst = std::max(worst, std::fabs(p.rho[i] / rho - 1));
      worst_n = std::max(worst_n, std::fabs(p.num_ngb[i] - 32));
    }
    EXPECT_LT(comm.max(worst), 1e-12) << "kind " << kind;
    EXPECT_LE(comm.max(worst_n), 0.25 * 32) << "kind " << kind;
  }
}

// Velocity divergence and curl (numerics.md 2.5) of a smooth periodic field, v = 0.1 (sin kx, 0,
// sin ky): the SPH estimator carries an O((kH)^2) smoothing error, a few per cent at
// H = 2 dx with dx = 1/24 (kH = 0.52), so 5% of the amplitude 0.1 k bounds it.
TEST(Density, VelocityDivergenceOfSmoothField) {
  mpi::Communicator comm;
  const Box box = Box::periodic_box({1, 1, 1}, 3);
  Global g = lattice<3>(24, 1.0);
  const double k = 2 * M_PI;
  for (std::size_t i = 0; i < g.pos.size(); ++i)
    g.vel[i] = {0.1 * std::sin(k * g.pos[i][0]), 0.0, 0.1 * std::sin(k * g.pos[i][1])};
  particles::ParticleStore p = distribute(comm, g, box);
  run<3, kernels::CubicSpline<3>>(comm, p, box, 32, 0.05);
  double err_div = 0, err_curl = 0;
  for (std::size_t i = 0; i < p.n_gas(); ++i) {
    const double div = 0.1 * k * std::cos(k * p.pos[i][0]);
    // curl v = (d vz/dy - d vy/dz, d vx/dz - d vz/dx, d vy/dx - d vx/dy) = (0.1 k cos(k y), 0, 0)
    const double curl_x = 0.1 * k * std::cos(k * p.pos[i][1]);
    err_div = std::max(err_div, std::fabs(p.div_v[i] - div));
    err_curl = std::max(err_curl, std::fabs(p.curl_v[i][0] - curl_x));
  }
  EXPECT_LT(comm.max(err_div), 0.05 * 0.1 * k);
  EXPECT_LT(comm.max(err_curl), 0.05 * 0.1 * k);
}

// The least-squares velocity gradient (ViscosityReconstruction), on a random set in an open box
// with a linear field v = M x + v0: exact to round-off for every particle, also at the edges
// where the neighbours sit on one side (grad v = G E^-1 reproduces linear fields), on 1, 2 and
// 3 ranks. The tolerance allows the round-off of the sums and of E^-1 for N_cond up to ~1e3.
TEST(Density, VelocityGradientExactForLinearFields) {
  mpi::Communicator comm;
  const Box box;  // open
  Global g;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const double M[3][3] = {{0.3, -1.2, 0.5}, {2.0, 0.1, -0.7}, {-0.4, 0.9, -1.5}};
  for (int i = 0; i < 3000; ++i) {
    const Vec3 x{u(rng), u(rng), u(rng)};
    Vec3 v{0.2, -0.1, 0.3};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) v[a] += M[a][b] * x[b];
    g.pos.push_back(x);
    g.vel.push_back(v);
    g.mass.push_back(1.0 / 3000);
  }
  particles::ParticleStore p;
  p.with_velocity_gradient = true;
  {
    particles::ParticleStore q = distribute(comm, g, box);
    p.resize(q.size(), q.n_gas());
    p.pos = q.pos;
    p.vel = q.vel;
    p.vel_pred = q.vel_pred;
    p.mass = q.mass;
    p.id = q.id;
    p.type = q.type;
  }
  ASSERT_EQ(p.grad_vel.size(), p.n_gas());
  std::vector<std::size_t> active(p.n_gas());
  for (std::size_t i = 0; i < active.size(); ++i) active[i] = i;
  hydro::DensityOptions o;
  o.des_num_ngb = 32;
  o.max_num_ngb_deviation = 1;
  o.guess_hsml = true;
  o.velocity_gradient = true;
  hydro::compute_density_impl<3, kernels::CubicSpline<3>>(comm, box, p, active, o);
  double err = 0;
  for (std::size_t i = 0; i < p.n_gas(); ++i)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) err = std::max(err, std::fabs(p.grad_vel[i][a][b] - M[a][b]));
  EXPECT_LT(comm.max(err), 1e-10);
}

// An isolated pair cannot reach 32 neighbours: H stops at MaxHsml and the particles are
// counted as at the limit instead of looping.
TEST(Density, IsolatedParticlesStopAtMaxHsml) {
  mpi::Communicator comm;
  Box box;  // open
  Global g;
  g.pos = {{0, 0, 0}, {0.1, 0, 0}};
  g.vel = {{0, 0, 0}, {0, 0, 0}};
  g.mass = {1, 1};
  particles::ParticleStore p = distribute(comm, g, box);
  std::vector<std::size_t> active(p.n_gas());
  for (std::size_t i = 0; i < active.size(); ++i) active[i] = i;
  hydro::DensityOptions o;
  o.max_hsml = 0.5;
  o.guess_hsml = true;
  auto st = hydro::compute_density_impl<3, kernels::CubicSpline<3>>(comm, box, p, active, o);
  EXPECT_EQ(st.at_limit, 2);
  for (std::size_t i = 0; i < p.n_gas(); ++i) EXPECT_DOUBLE_EQ(p.hsml[i], 0.5);
}

// numerics.md 2.3 (GIZMO): f_N = min(2, sqrt(1 + (N_cond - 100)/1000)) above N_cond = 100, and
// at least min(FCE/0.35, 2) where FCE > 0.35.
TEST(Density, MfmNeighbourFactor) {
  using hydro::detail::mfm_neighbour_factor;
  EXPECT_EQ(mfm_neighbour_factor(1.0, 0.0), 1.0);
  EXPECT_EQ(mfm_neighbour_factor(100.0, 0.35), 1.0);
  EXPECT_NEAR(mfm_neighbour_factor(1100.0, 0.0), std::sqrt(2.0), 1e-15);
  EXPECT_EQ(mfm_neighbour_factor(1e6, 0.0), 2.0);
  EXPECT_NEAR(mfm_neighbour_factor(1.0, 0.5), 0.5 / 0.35, 1e-15);
  EXPECT_EQ(mfm_neighbour_factor(1.0, 3.0), 2.0);
  EXPECT_NEAR(mfm_neighbour_factor(1100.0, 0.525), 1.5, 1e-15);  // the larger of the two
}

// With the MFM neighbour control, a particle whose stored condition number asks for f_N = 2
// converges to twice the neighbour number (within twice the tolerance); the others keep N_t.
TEST(Density, MfmNeighbourControlRaisesTheTarget) {
  mpi::Communicator comm;
  const Box box = Box::periodic_box({1, 1, 1}, 3);
  particles::ParticleStore p = distribute(comm, lattice<3>(12, 1.0), box);
  p.n_cond.assign(p.n_gas(), 1.0);
  p.fce.assign(p.n_gas(), 0.0);
  for (std::size_t i = 0; i < p.n_gas(); ++i)
    if (p.id[i] % 7 == 0) p.n_cond[i] = 1e5;  // f_N = 2
  std::vector<std::size_t> active(p.n_gas());
  for (std::size_t i = 0; i < active.size(); ++i) active[i] = i;
  hydro::DensityOptions o;
  o.des_num_ngb = 32;
  o.max_num_ngb_deviation = 0.05;
  o.guess_hsml = true;
  o.own_mass_density = true;
  o.mfm_neighbour_control = true;
  const auto st = hydro::compute_density_impl<3, kernels::CubicSpline<3>>(comm, box, p, active, o);
  long long raised = 0;
  for (std::size_t i = 0; i < p.n_gas(); ++i) {
    const bool r = p.id[i] % 7 == 0;
    raised += r;
    // h-solver tolerance: 0.05 neighbours, scaled by f_N for the raised ones.
    EXPECT_NEAR(p.num_ngb[i], r ? 64.0 : 32.0, r ? 0.1 : 0.05) << "ID " << p.id[i];
  }
  EXPECT_EQ(st.raised, comm.sum(raised));
}
