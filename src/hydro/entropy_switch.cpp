// GIZMO's particle-level energy-entropy switch (entropy_switch.hpp).
#include "gadfly/hydro/entropy_switch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gadfly/base/pod_bytes.hpp"
#include "gadfly/base/types.hpp"
#include "gadfly/log/logger.hpp"

namespace gadfly::hydro {

double EntropySwitch::apply(particles::ParticleStore& p, std::size_t i, double u_old, double u_new,
                            double a) {
  // numerics.md 4.11 (GIZMO ENERGY_ENTROPY_SWITCH_IS_ACTIVE): where the gravitational energy
  // across a particle, e_pot = m |g| dx with dx = (m / rho)^(1/D), dwarfs its thermal energy,
  // 0.01 e_pot > m max(u_old / 2, u_new), the step's u change is the adiabatic one alone.
  // GIZMO integrates du/dt = -(P / rho) div v; the density obeys d rho / dt = -rho div v, so
  // u_old (rho / rho_old)^(gamma - 1) (the entropic function held) is that equation's exact
  // solution over the step. The coefficient is GIZMO's. Use: cold collapse, where velocity
  // noise far above c_s shock-heats a gas whose u is negligible (numerics.md 8.11); a real
  // shock heats above the threshold in its first step and keeps its energy equation.
  // Comoving (numerics.md 7.1): rho_sync holds the physical rho_c / a^3; |g| dx is physical,
  // |g_c| / a^2 times a dx_c.
  constexpr double kCoefficient = 0.01;
  const double rho_old = p.rho_sync[i], rho = p.rho[i] / (a * a * a);
  double u = u_new;
  if (rho_old > 0 && rho > 0) {  // not at the first closing (no step behind it)
    Vec3 g = p.acc_grav[i];      // TreePM: the short range, plus the long range of the PM step
    if (p.with_pm)
      for (int d = 0; d < 3; ++d) g[d] += p.acc_pm[i][d];
    const double dx = std::pow(p.mass[i] / rho, 1.0 / kDim);  // physical
    const double e_pot = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]) / (a * a) * dx;
    if (kCoefficient * e_pot > std::max(0.5 * u_old, u_new)) {
      u = u_old * std::pow(rho / rho_old, gamma_ - 1);
      ++step_count_;
      step_energy_ += p.mass[i] * (u - u_new);
    }
  }
  p.rho_sync[i] = rho;
  return u;
}

void EntropySwitch::report_step(const mpi::Communicator& comm, long long step) {
  if (!on_) return;
  const long long n = comm.sum(static_cast<long long>(step_count_));
  const double e = comm.ordered_sum(step_energy_);
  step_count_ = 0;
  step_energy_ = 0;
  if (n == 0) return;
  run_count_ += static_cast<std::uint64_t>(n);
  run_energy_ += e;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "ENTROPY SWITCH step %lld: %lld particle step(s) took the adiabatic u, energy "
                "changed by %.6e (run: %llu, %.6e)",
                step, n, e, (unsigned long long)run_count_, run_energy_);
  log::info(buf);
}

void EntropySwitch::report_run() const {
  if (!on_) return;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "ENTROPY SWITCH totals: %llu particle step(s) took the adiabatic u, energy "
                "changed by %.6e",
                (unsigned long long)run_count_, run_energy_);
  log::info(buf);
}

std::string EntropySwitch::run_totals() const {
  struct Totals {
    std::uint64_t count;
    double energy;
  };
  return pod_bytes(Totals{run_count_, run_energy_});
}

bool EntropySwitch::restore_run_totals(const std::string& bytes) {
  struct Totals {
    std::uint64_t count;
    double energy;
  } t;
  if (!from_pod_bytes(bytes, t)) return false;
  run_count_ = t.count;
  run_energy_ = t.energy;
  return true;
}

}  // namespace gadfly::hydro
