// The gravity phases of a step: the tree force of the active particles (before their new time
// steps) and the kick that pays it with the mode-C weights (numerics.md 5.3-5.4, 6.4-6.5).
#include <cmath>

#include "gadfly/core/simulation.hpp"
#include "gadfly/gravity/softening.hpp"
#include "gadfly/log/logger.hpp"
#include "gadfly/time/pair_schedule.hpp"

namespace gadfly {

double Simulation::softening_of(std::size_t i) const {
  return settings_.softening[static_cast<std::size_t>(particles_.type[i])];
}

double Simulation::total_acceleration(std::size_t i) const {
  Vec3 a = particles_.acc_grav[i];
  if (i < particles_.n_gas())
    for (int d = 0; d < 3; ++d) a[d] += particles_.acc_hydro[i][d];
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

void Simulation::compute_gravity(bool first) {
  if (!settings_.self_gravity) return;
  log::ScopedTimer t(timers_, kGravity);
  std::vector<std::size_t> active;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (is_active(i)) active.push_back(i);
  std::vector<double> h_soft(particles_.size()), a_old(particles_.size(), 0.0);
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    h_soft[i] = gravity::kSplineSupportPerEps * softening_of(i);
    if (!first) a_old[i] = total_acceleration(i);
  }
  gravity::TreeSettings s = settings_.gravity;
  s.G = settings_.units.gravity_internal;
  // GADGET: the first force computation has no |a_old| and uses the geometric criterion; with
  // the relative criterion it is repeated with the |a| it found.
  if (first) {
    gravity::TreeSettings geo = s;
    geo.opening = gravity::Opening::Geometric;
    gravity::compute_tree_gravity(comm_, particles_, h_soft, a_old, active, geo);
    if (s.opening == gravity::Opening::Geometric) return;
    for (std::size_t i : active) a_old[i] = total_acceleration(i);
  }
  const gravity::GravityStats st =
      gravity::compute_tree_gravity(comm_, particles_, h_soft, a_old, active, s);
  if (first && st.targets > 0)
    log::info("GRAVITY: tree with " + std::string(s.quadrupole ? "quadrupoles" : "monopoles") +
              ", " +
              (s.opening == gravity::Opening::Relative
                   ? "relative criterion ErrTolForceAcc " + log::format_g(s.alpha, 4)
                   : "geometric criterion ErrTolTheta " + log::format_g(s.theta, 4)) +
              ", G = " + log::format_g(s.G, 10) +
              "; first force: " + log::format_g(double(st.node_terms) / double(st.targets), 4) +
              " nodes and " + log::format_g(double(st.particle_terms) / double(st.targets), 4) +
              " particles per particle");
}

void Simulation::kick() {
  if (!settings_.self_gravity) return;
  log::ScopedTimer t(timers_, kGravity);
  // Each active particle pays its acceleration over its own interval (the pair weight of a
  // particle with itself): the arrears of its last step and the first half of the new one, of
  // which the second part is prepaid (numerics.md 5.4 mode C, as the hydro pairs).
  const double half_tick = 0.5 * timeline_.tick_length();
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (!is_active(i)) continue;
    const time::StepSchedule sched = time::schedule_of(particles_, i);
    const time::PairWeight w = time::pair_weight(sched, sched, ti_current_);
    const double wt = w.weight2 * half_tick, wp = w.prepaid2 * half_tick;
    const Vec3 v_old = particles_.vel[i], prepaid_old = particles_.prepaid_vel[i];
    for (int d = 0; d < 3; ++d) {
      particles_.vel[i][d] += particles_.acc_grav[i][d] * wt;
      particles_.prepaid_vel[i][d] += particles_.acc_grav[i][d] * wp;
    }
    if (i < particles_.n_gas()) scheme_.gravity_kick(particles_, i, v_old, prepaid_old);
  }
}

}  // namespace gadfly
