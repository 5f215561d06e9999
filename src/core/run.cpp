// The main loop: one iteration per sync point of the integer timeline (DESIGN.md section 1).
#include <algorithm>

#include "gadfly/base/error.hpp"
#include "gadfly/core/simulation.hpp"
#include "gadfly/log/logger.hpp"
#include "gadfly/log/timers.hpp"

namespace gadfly {

void Simulation::begin_run() {
  update_domain();  // Peano-Hilbert decomposition, balanced by cost
  hold_frozen();    // frozen particles start at rest, whatever the ICs say
  start_segment(settings_.time_begin);
  compute_density();      // h, rho, Omega, div v, curl v for all gas; entropic function from u
  compute_gravity(true);  // geometric, then repeated with the relative criterion
  // The snapshot at TimeBegin holds Density and SmoothingLength of the first density loop,
  // and the potential and acceleration of the first force computation.
  if (schedule_->time_of(0) == settings_.time_begin || settings_.time_max == settings_.time_begin)
    write_snapshot();
  if (settings_.time_max == settings_.time_begin) return;
  assign_time_steps();     // CFL, gravity, MaxSizeTimestep, neighbour bin rule
  compute_hydro_forces();  // first half-kicks (pair weights of numerics.md 5.4)
  kick();                  // the first half-kick of gravity
  hold_frozen();           // frozen particles keep zero velocity
  finish_step();
  log_step();
}

void Simulation::run() {
  while (current_time() < settings_.time_max) {
    if (at_segment_end()) {  // all particles are synchronised at an output time
      if (stop_requested_) break;
      close_segment();  // snapshot if due; the next segment starts here
      continue;
    }
    drift_to(find_next_sync_point());  // positions of all; predicted state of inactive gas
    update_domain();                   // particle exchange, re-decomposition when due
    compute_density();                 // density loop for the active gas
    compute_gravity(false);            // tree gravity of the active particles (all types)
    assign_time_steps();               // new steps of the active particles
    compute_hydro_forces();            // pair impulses (second and first half-kicks), wake-ups
    kick();                            // gravity's second and first half-kicks
    hold_frozen();                     // frozen particles keep zero velocity
    finish_step();                     // close the step: synchronised state of the active
    log_step();                        // progress line, info.txt, cpu.txt, energy.txt
    check_run_limits();                // MaxMemSize, TimeLimitCPU
  }
  if (floor_events_ > 0)
    log::info("FLOOR: run total " + std::to_string(floor_events_) +
              " particle(s) raised to u_min, energy added " + log::format_g(floor_energy_, 17));
  if (stop_requested_ && current_time() < settings_.time_max) {  // TimeLimitCPU, synchronised
    if (last_snapshot_time_ != current_time()) write_snapshot();
    scheme_.report_run();
    entropy_switch_.report_run();
    report_gravity();
    log::info("END: stopped by TimeLimitCPU at time " + log::format_g(current_time(), 10) +
              " after " + std::to_string(step_) +
              " steps, before TimeMax = " + log::format_g(settings_.time_max, 10) +
              "; the last snapshot holds every particle "
              "at that time (restart files arrive later: continue from it as new ICs)");
    return;
  }
  close_segment();  // the snapshot at TimeMax
  if (settings_.any_frozen())
    log::info("FROZEN: the frozen particles absorbed kinetic energy " +
              log::format_g(frozen_work_, 10) + " in total");
  scheme_.report_run();
  entropy_switch_.report_run();
  report_gravity();
  log::info("END: reached TimeMax = " + std::to_string(settings_.time_max) + " after " +
            std::to_string(step_) + " steps");
}

void Simulation::check_run_limits() {
  // One collective per step: the largest wall-clock time since the start and the largest peak
  // memory over the ranks.
  double figures[2] = {log::wall_seconds() - wall_start_, log::peak_resident_mb()};
  comm_.allreduce(figures, 2, mpi::Op::Max);
  if (settings_.max_mem_size_mb > 0 && figures[1] > double(settings_.max_mem_size_mb))
    throw RunError("MaxMemSize: a rank's peak resident memory is " + log::format_g(figures[1], 4) +
                   " MB after step " + std::to_string(step_) +
                   ", above MaxMemSize = " + std::to_string(settings_.max_mem_size_mb) +
                   " MB: raise MaxMemSize or run on more ranks");
  // GADGET-4 stops at 85 % of TimeLimitCPU, leaving time for the last outputs. The run goes on
  // to the next tick at which every particle is synchronised (the latest end of a current step;
  // assign_time_steps lets no new step cross it) and stops there with a snapshot.
  if (stop_requested_ || figures[0] < 0.85 * settings_.time_limit_cpu) return;
  stop_requested_ = true;
  long long latest = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    latest = std::max<long long>(latest, particles_.ti_end[i]);
  ti_stop_ = static_cast<IntTime>(comm_.allreduce(latest, mpi::Op::Max));
  if (pm_) ti_stop_ = std::max(ti_stop_, pm_ti_end_);  // TreePM: the PM step's end syncs all
  log::info("TIMELIMIT: " + log::format_g(figures[0], 4) + " s of TimeLimitCPU = " +
            log::format_g(settings_.time_limit_cpu, 6) + " s used (85 % reached) at time " +
            log::format_g(current_time(), 10) + ": the run stops at time " +
            log::format_g(
                ti_stop_ == time::kTimelineEnd ? segment_end_ : timeline_.time_of(ti_stop_), 10) +
            ", where every particle is synchronised, with a final snapshot");
}

}  // namespace gadfly
