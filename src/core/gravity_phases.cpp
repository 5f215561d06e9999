// The gravity phases of a step: the tree force of the active particles (before their new time
// steps) and the kick that pays it with the mode-C weights (numerics.md 5.3-5.4, 6.4-6.5).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "gadfly/base/threads.hpp"
#include "gadfly/core/simulation.hpp"
#include "gadfly/gravity/adaptive_softening.hpp"
#include "gadfly/gravity/softening.hpp"
#include "gadfly/log/logger.hpp"
#include "gadfly/time/pair_schedule.hpp"

namespace gadfly {

double Simulation::type_softening(int t) const {
  // GADGET-4: comoving runs soften at min(SofteningComovingClass, SofteningMaxPhysClass / a).
  const double eps = settings_.softening[static_cast<std::size_t>(t)];
  const double max_phys = settings_.softening_max_phys[static_cast<std::size_t>(t)];
  return cosmo_ && max_phys > 0 ? std::min(eps, max_phys / current_time()) : eps;
}

double Simulation::softening_of(std::size_t i) const {
  const double eps = type_softening(particles_.type[i]);
  if (settings_.adaptive_gas_softening && i < particles_.n_gas())
    return gravity::adaptive_support(particles_.hsml[i], gravity::kSplineSupportPerEps * eps) /
           gravity::kSplineSupportPerEps;
  return eps;
}

std::vector<double> Simulation::adaptive_xi() const {
  std::vector<double> xi(particles_.size(), -1.0);
  std::copy(particles_.grav_xi.begin(), particles_.grav_xi.end(), xi.begin());
  return xi;
}

bool Simulation::keep_gravity_tree() const {
  if (!settings_.self_gravity || !grav_tree_.built() || settings_.tree_update_frequency <= 0)
    return false;
  // GADGET-2's rule, looking one step ahead: rebuild once the forces of this step and those
  // computed on the kept tree since its build reach the given fraction of all particles (so a
  // step with many active particles gets a new tree, and a run of small steps shares one).
  long long counts[2] = {0, static_cast<long long>(particles_.size())};
  for (std::size_t i = 0; i < particles_.size(); ++i) counts[0] += is_active(i) ? 1 : 0;
  comm_.allreduce(counts, 2, mpi::Op::Sum);
  return double(run_.forces_on_kept_tree + counts[0]) <
         settings_.tree_update_frequency * static_cast<double>(counts[1]);
}

double Simulation::total_acceleration(std::size_t i) const {
  Vec3 a = particles_.acc_grav[i];
  if (particles_.with_pm)  // GADGET: the step and the opening criterion see short + long range
    for (int d = 0; d < 3; ++d) a[d] += particles_.acc_pm[i][d];
  if (i < particles_.n_gas())
    for (int d = 0; d < 3; ++d) a[d] += particles_.acc_hydro[i][d];
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

void Simulation::compute_gravity(bool first) {
  if (!settings_.gravity_on()) return;
  log::ScopedTimer t(timers_, kGravity);
  std::vector<std::size_t> active;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (is_active(i)) active.push_back(i);
  if (settings_.self_gravity)
    compute_self_gravity(active, first);
  else
    for (std::size_t i : active) {
      particles_.acc_grav[i] = {0, 0, 0};
      particles_.potential[i] = 0;
    }
  // The static external field adds to the acceleration; its potential energy is taken from
  // the current positions in the statistics, so `potential` keeps the self-gravity part.
  if (settings_.external.active())
    for (std::size_t i : active) settings_.external.add(particles_.pos[i], particles_.acc_grav[i]);
}

void Simulation::set_up_cosmology(bool convert_ic_velocities) {
  cosmology::CosmologyParams c;
  c.omega0 = settings_.omega0;
  c.omega_lambda = settings_.omega_lambda;
  c.hubble_internal =
      cosmology::hubble_internal(settings_.units.length_cm, settings_.units.velocity_cm_s);
  cosmo_ = std::make_unique<cosmology::Background>(c, settings_.time_begin, settings_.time_max);
  // The ICs carry GADGET's u = v_pec / sqrt(a) (or, with ICVelocitiesArePeculiar 1, v_pec);
  // the integrator the canonical w = a^2 dx/dt = a v_pec = a^(3/2) u (numerics.md 7.1).
  const double f =
      settings_.ic_velocities_peculiar ? settings_.time_begin : std::pow(settings_.time_begin, 1.5);
  if (convert_ic_velocities)
    for (Vec3& v : particles_.vel)
      for (double& x : v) x *= f;
  log::info("COSMOLOGY: Omega0 " + log::format_g(c.omega0, 6) + ", OmegaLambda " +
            log::format_g(c.omega_lambda, 6) + ", H0 = " + log::format_g(c.hubble_internal, 8) +
            " internal, a from " + log::format_g(settings_.time_begin, 8) + " to " +
            log::format_g(settings_.time_max, 8) +
            " (z = " + log::format_g(1 / settings_.time_begin - 1, 6) + " to " +
            log::format_g(1 / settings_.time_max - 1, 6) + ")");
  for (int t = 0; t < kNumTypes; ++t) {
    const double eps = settings_.softening[t], max_phys = settings_.softening_max_phys[t];
    if (max_phys > 0 && eps > 0)
      log::info("COSMOLOGY: type " + std::to_string(t) + " softens at " + log::format_g(eps, 6) +
                " comoving, at most " + log::format_g(max_phys, 6) +
                " physical (SofteningMaxPhysClass): comoving " + log::format_g(max_phys, 6) +
                " / a from a = " + log::format_g(max_phys / eps, 6));
  }
}

void Simulation::set_up_periodic_gravity() {
  if (!box_.any_periodic()) return;
  const auto t0 = std::chrono::steady_clock::now();
  const double side = box_.len[0];
  settings_.gravity.box = side;
  std::string what;
  if (settings_.pm_grid > 0) {
    pm_ = std::make_unique<gravity::PmMesh>(comm_, box_.lo, side, settings_.pm_grid,
                                            settings_.pm_asmth);
    settings_.gravity.pm_split = pm_->split_scale();
    settings_.gravity.pm_cut = settings_.pm_rcut;
    what = "TreePM, PMGRID " + std::to_string(settings_.pm_grid) +
           ", r_s = " + log::format_g(pm_->split_scale(), 5) + " (ASMTH " +
           log::format_g(settings_.pm_asmth, 4) + "), short range to " +
           log::format_g(settings_.pm_rcut, 4) + " r_s (RCUT)";
  } else {
    ewald_ = std::make_unique<gravity::EwaldTable>(comm_, side);
    settings_.gravity.ewald = ewald_.get();
    what = "tree with Ewald's correction, table of " +
           std::to_string(gravity::EwaldTable::kCells + 1) + "^3 points";
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log::info("GRAVITY: periodic cube of side " + log::format_g(side, 10) + ": " + what + " (" +
            log::format_g(seconds, 3) + " s)");
}

std::vector<double> Simulation::softening_supports() const {
  std::vector<double> h_soft(particles_.size());
  for (std::size_t i = 0; i < particles_.size(); ++i)
    h_soft[i] = gravity::kSplineSupportPerEps * softening_of(i);
  return h_soft;
}

void Simulation::compute_self_gravity(const std::vector<std::size_t>& active, bool first) {
  std::vector<double> xi;
  if (settings_.adaptive_gas_softening) {
    // PM07's xi of the active gas from this sync point's H (the inactive keep theirs).
    std::vector<std::size_t> active_gas;
    for (std::size_t i : active)
      if (i < particles_.n_gas()) active_gas.push_back(i);
    const double h_min = gravity::kSplineSupportPerEps * type_softening(0);
    gravity::compute_adaptive_xi(comm_, box_, particles_, active_gas, h_min);
    xi = adaptive_xi();
  }
  const std::vector<double>* xi_or_null = xi.empty() ? nullptr : &xi;
  const std::vector<double> h_soft = softening_supports();
  std::vector<double> a_old(particles_.size(), 0.0);
  if (!first)
    for (std::size_t i = 0; i < particles_.size(); ++i) a_old[i] = total_acceleration(i);
  gravity::TreeSettings s = settings_.gravity;
  s.G = settings_.units.gravity_internal;
  // TreePM: at the end of a PM step (every particle is active there) the mesh's long-range
  // force of all particles at their current positions, kept for the PM step's kicks (numerics.md
  // 6.3, GADGET's GravPM); acc_grav holds the tree's short range alone.
  if (pm_due()) {
    const auto t0 = std::chrono::steady_clock::now();
    pm_->compute(comm_, particles_, s.G, particles_.acc_pm, particles_.potential_pm);
    run_.pm_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++run_.pm_computations;
  }
  // A new tree after every exchange of particles (update_domain), else the kept one with its
  // moments recomputed at the drifted positions.
  const bool kept = grav_tree_.built();
  if (kept) {
    run_.tree_refresh_seconds += grav_tree_.refresh(particles_, h_soft, xi_or_null);
    ++run_.tree_refreshes;
  } else {
    run_.grav_totals.build_seconds += grav_tree_.build(comm_, particles_, h_soft, xi_or_null, s);
    ++run_.tree_builds;
  }
  // GADGET: the first force computation has no |a_old| and uses the geometric criterion; with
  // the relative criterion it is repeated with the |a| it found (on the same tree).
  gravity::TreeSettings geo = s;
  geo.opening = gravity::Opening::Geometric;
  gravity::GravityStats st;
  if (first) st = grav_tree_.compute(comm_, particles_, h_soft, a_old, active, geo, xi_or_null);
  if (!first || s.opening == gravity::Opening::Relative) {
    if (first)  // |a_old| of the repeat includes the external field, as every later one does
      for (std::size_t i : active) {
        Vec3 a = particles_.acc_grav[i];
        if (pm_)
          for (int d = 0; d < 3; ++d) a[d] += particles_.acc_pm[i][d];
        if (settings_.external.active()) settings_.external.add(particles_.pos[i], a);
        if (i < particles_.n_gas())
          for (int d = 0; d < 3; ++d) a[d] += particles_.acc_hydro[i][d];
        a_old[i] = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
      }
    st = grav_tree_.compute(comm_, particles_, h_soft, a_old, active, s, xi_or_null);
  }
  if (pm_)  // the potential of the snapshots and statistics: short + long range
    for (std::size_t i : active) particles_.potential[i] += particles_.potential_pm[i];
  run_.forces_on_kept_tree = kept ? run_.forces_on_kept_tree + st.targets : 0;
  run_.grav_totals.targets += st.targets;
  run_.grav_totals.node_terms += st.node_terms;
  run_.grav_totals.particle_terms += st.particle_terms;
  run_.grav_totals.exported += st.exported;
  run_.grav_totals.walk_seconds += st.walk_seconds;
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

std::vector<double> Simulation::current_potential() {
  log::ScopedTimer t(timers_, kGravity);
  // A walk for every particle at the current (drifted) positions; the accelerations and
  // potentials of the integration are kept as they are.
  const std::vector<Vec3> acc = particles_.acc_grav;
  const std::vector<double> pot = particles_.potential;
  std::vector<std::size_t> all(particles_.size());
  std::vector<double> h_soft(particles_.size()), a_old(particles_.size());
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    all[i] = i;
    h_soft[i] = gravity::kSplineSupportPerEps * softening_of(i);
    a_old[i] = total_acceleration(i);
  }
  gravity::TreeSettings s = settings_.gravity;
  s.G = settings_.units.gravity_internal;
  // The potential is that of the symmetrised kernels; xi (forces only) as last computed.
  const std::vector<double> xi =
      settings_.adaptive_gas_softening ? adaptive_xi() : std::vector<double>{};
  gravity::compute_tree_gravity(comm_, particles_, h_soft, a_old, all, s,
                                xi.empty() ? nullptr : &xi);
  std::vector<double> now = particles_.potential;
  if (pm_) {
    std::vector<Vec3> pm_acc;
    std::vector<double> pm_pot;
    pm_->compute(comm_, particles_, s.G, pm_acc, pm_pot);
    for (std::size_t i = 0; i < now.size(); ++i) now[i] += pm_pot[i];
  }
  particles_.acc_grav = acc;
  particles_.potential = pot;
  return now;
}

void Simulation::report_gravity() const {
  if (!settings_.self_gravity || run_.grav_totals.targets == 0) return;
  // Core-seconds over all ranks and their threads per particle force (the benchmark's figure,
  // scripts/bench_gravity.py): wall seconds x ranks x threads.
  const double cores = threads::count();
  const double core_s =
      cores * comm_.sum(run_.grav_totals.build_seconds + run_.tree_refresh_seconds +
                        run_.grav_totals.walk_seconds);
  const double n = double(run_.grav_totals.targets);
  log::info("GRAVITY totals: " + std::to_string(run_.grav_totals.targets) + " particle forces, " +
            log::format_g(run_.grav_totals.node_terms / n, 5) + " nodes and " +
            log::format_g(run_.grav_totals.particle_terms / n, 5) + " particles per force, " +
            log::format_g(1e6 * core_s / n, 5) + " us per particle per force (tree build " +
            log::format_g(1e6 * cores * comm_.sum(run_.grav_totals.build_seconds) / n, 4) +
            ", refresh " +
            log::format_g(1e6 * cores * comm_.sum(run_.tree_refresh_seconds) / n, 4) + ", walk " +
            log::format_g(1e6 * cores * comm_.sum(run_.grav_totals.walk_seconds) / n, 4) +
            "; core-us over all ranks and threads), " + std::to_string(run_.grav_totals.exported) +
            " exports, " + std::to_string(run_.tree_builds) + " tree builds and " +
            std::to_string(run_.tree_refreshes) + " refreshes (TreeDomainUpdateFrequency " +
            log::format_g(settings_.tree_update_frequency, 4) + ")");
  if (pm_)
    log::info("GRAVITY PM: " + std::to_string(run_.pm_computations) +
              " mesh force computations of " + std::to_string(pm_->grid()) + "^3, " +
              log::format_g(
                  comm_.sum(run_.pm_seconds) / std::max<long long>(run_.pm_computations, 1), 4) +
              " core-s each (over all ranks)");
}

double Simulation::gravity_kick_factor(IntTime t1, IntTime t2) const {
  if (cosmo_) return cosmo_->kick_gravity_loga(timeline_.tau_of(t1), timeline_.tau_of(t2));
  return static_cast<double>(t2 - t1) * timeline_.tick_length();
}

IntTime Simulation::pm_step_ticks() const {
  if (run_.ti_current == time::kTimelineEnd)
    return 0;  // a segment's end: the closing half-kick only
  double dt = settings_.max_size_timestep;
  // GADGET-2's displacement limit (numerics.md 6.3): per type, the rms particle moves at most
  // MaxRMSDisplacementFac of min(mean spacing, r_s) in one PM step: dt = fac min(d, r_s) / v_rms
  // with dx/dt = w / a^2 (comoving), in ln a times H: d ln a = fac a^2 H min(d, r_s) / w_rms.
  std::array<double, 2 * kNumTypes> sums{};  // sum of |w|^2, count
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const Vec3& w = particles_.vel[i];
    sums[particles_.type[i]] += w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    sums[kNumTypes + particles_.type[i]] += 1;
  }
  comm_.allreduce(sums.data(), static_cast<int>(sums.size()), mpi::Op::Sum);
  const double a = scale_factor();
  const double to_step = cosmo_ ? a * a * cosmo_->hubble(a) : 1.0;
  for (int t = 0; t < kNumTypes; ++t) {
    const double n = sums[kNumTypes + t];
    if (n == 0 || sums[t] == 0) continue;
    const double spacing = box_.len[0] / std::cbrt(n);
    const double dt_t = settings_.pm_max_rms_displacement * to_step *
                        std::min(spacing, pm_->split_scale()) / std::sqrt(sums[t] / n);
    dt = std::min(dt, dt_t);
  }
  int bin = time::Timeline::aligned_bin(run_.ti_current, std::max(timeline_.bin_for_step(dt), 1));
  return IntTime(1) << bin;
}

void Simulation::kick() {
  if (!settings_.gravity_on()) return;
  log::ScopedTimer t(timers_, kGravity);
  // TreePM: where a PM step began now, every particle also gets the long-range kick from where
  // the last one paid to the new PM step's midpoint (GADGET's PM half-kicks, numerics.md 6.3),
  // with the mesh force of now. It is not prepaid: the synchronised velocity subtracts what lies
  // beyond now (finish_step), so the hydro pairs see velocities of one instant.
  const bool pm_kick = pm_ && run_.pm_ti_begin == run_.ti_current;
  const IntTime pm_mid = run_.pm_ti_begin + (run_.pm_ti_end - run_.pm_ti_begin) / 2;
  const double w_pm = pm_kick ? gravity_kick_factor(run_.pm_ti_paid, pm_mid) : 0.0;
  // Each active particle pays its acceleration over its own interval (the pair weight of a
  // particle with itself): the arrears of its last step and the first half of the new one, of
  // which the second part is prepaid (numerics.md 5.4 mode C, as the hydro pairs).
  const double half_tick = 0.5 * timeline_.tick_length();
  const double sf = scale_factor();
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (!is_active(i) || is_frozen(i)) continue;
    const time::StepSchedule sched = time::schedule_of(particles_, i);
    const time::PairWeight w = time::pair_weight(sched, sched, run_.ti_current);
    double wt = w.weight2 * half_tick, wp = w.prepaid2 * half_tick;
    if (cosmo_) {
      // The interval in ln a, from where the last kick prepaid to now + half the new step:
      // dw = g_c K_g over it (numerics.md 7.2), of which the part beyond now is prepaid.
      const double now = timeline_.tau_of(run_.ti_current);
      const double x1 = now - (w.weight2 - w.prepaid2) * half_tick, x2 = now + wp;
      wt = cosmo_->kick_gravity_loga(x1, x2);
      wp = cosmo_->kick_gravity_loga(now, x2);
    }
    const Vec3 v_old = particles_.vel[i], prepaid_old = particles_.prepaid_vel[i];
    for (int d = 0; d < 3; ++d) {
      particles_.vel[i][d] += particles_.acc_grav[i][d] * wt;
      particles_.prepaid_vel[i][d] += particles_.acc_grav[i][d] * wp;
    }
    if (pm_kick)
      for (int d = 0; d < 3; ++d) particles_.vel[i][d] += particles_.acc_pm[i][d] * w_pm;
    if (i < particles_.n_gas()) scheme_.gravity_kick(particles_, i, v_old, prepaid_old, sf);
  }
  if (pm_kick) run_.pm_ti_paid = pm_mid;
}

}  // namespace gadfly
