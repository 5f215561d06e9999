// h solver on model neighbour-number functions N(H) (the real distributions are tested with the
// density loop in test_density.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "gadfly/hydro/h_solver.hpp"

using namespace gadfly::hydro;

namespace {
// Run the solver on N(H) with f_tilde = D / (dlnN/dlnH) estimated by finite differences.
int solve(const HSolverSettings& s, const std::function<double(double)>& n_of_h, double& H,
          HStatus& status) {
  HIterState st;
  for (;;) {
    double n = n_of_h(H);
    double dlnn = (std::log(n_of_h(H * 1.0001)) - std::log(n)) / std::log(1.0001);
    double f = dlnn > 0 ? s.dim / dlnn : 1.0;
    status = h_solver_step(s, st, H, n, f);
    if (status != HStatus::Continue) return st.iteration;
  }
}
}  // namespace

TEST(HSolver, PowerLawConvergesFromFarGuesses) {
  for (int dim = 1; dim <= 3; ++dim) {
    HSolverSettings s;
    s.dim = dim;
    s.target = dim == 3 ? 32 : (dim == 2 ? 16 : 4);
    s.tolerance = default_ngb_tolerance(s.target);
    auto n_of_h = [dim](double H) { return 5.0 * std::pow(H, dim); };
    for (double h0 : {1e-3, 0.3, 1.0, 7.0, 1e3}) {
      double H = h0;
      HStatus status;
      int iters = solve(s, n_of_h, H, status);
      EXPECT_EQ(status, HStatus::Converged) << "dim " << dim << " h0 " << h0;
      // The first evaluations use the strict tolerance, later ones the relaxed one of
      // numerics.md 2.2 item 5; a power law is hit within the strict one after few Newton steps.
      EXPECT_NEAR(n_of_h(H), s.target, 0.25 * s.target);
      EXPECT_LT(iters, 40);
    }
  }
}

TEST(HSolver, StepFunctionTerminatesByBracket) {
  // Lattice-like staircase: N jumps by whole shells, the target may be unreachable exactly.
  HSolverSettings s;
  s.dim = 3;
  s.target = 32;
  s.tolerance = 0.05;
  auto n_of_h = [](double H) { return std::floor(4.18879 * H * H * H) + 1; };
  double H = 0.5;
  HStatus status;
  int iters = solve(s, n_of_h, H, status);
  EXPECT_EQ(status, HStatus::Converged);
  EXPECT_LT(iters, s.max_iterations);
}

TEST(HSolver, IsolatedParticleStopsAtHmax) {
  HSolverSettings s;
  s.dim = 3;
  s.target = 32;
  s.h_max = 2.0;
  auto n_of_h = [](double) { return 1.0; };  // only itself, whatever H
  double H = 0.01;
  HStatus status;
  solve(s, n_of_h, H, status);
  EXPECT_EQ(status, HStatus::Converged);
  EXPECT_DOUBLE_EQ(H, 2.0);
}

TEST(HSolver, NeverLoopsForever) {
  HSolverSettings s;
  s.dim = 3;
  s.target = 32;
  s.max_iterations = 20;
  // Pathological: N oscillates around the target regardless of H.
  int calls = 0;
  auto n_of_h = [&calls](double) { return (++calls % 2) ? 10.0 : 100.0; };
  double H = 1.0;
  HStatus status;
  int iters = solve(s, n_of_h, H, status);
  EXPECT_LE(iters, 20);
  EXPECT_NE(status, HStatus::Continue);
}
