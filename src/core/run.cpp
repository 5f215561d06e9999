// The main loop: one iteration per sync point of the integer timeline (DESIGN.md section 1).
#include "gadfly/core/simulation.hpp"
#include "gadfly/log/logger.hpp"

namespace gadfly {

void Simulation::begin_run() {
  update_domain();       // Peano-Hilbert decomposition, balanced by cost
  start_segment(settings_.time_begin);
  compute_density();     // h, rho, Omega, div v, curl v for all gas; entropic function from u
  // The snapshot at TimeBegin holds Density and SmoothingLength of the first density loop.
  if (schedule_->time_of(0) == settings_.time_begin || settings_.time_max == settings_.time_begin)
    write_snapshot();
  if (settings_.time_max == settings_.time_begin) return;
  assign_time_steps();     // CFL, MaxSizeTimestep, neighbour bin rule
  compute_hydro_forces();  // first half-kicks (pair weights of numerics.md 5.4)
  finish_step();
  log_step();
}

void Simulation::run() {
  while (current_time() < settings_.time_max) {
    if (at_segment_end()) {  // all particles are synchronised at an output time
      close_segment();       // snapshot if due; the next segment starts here
      continue;
    }
    drift_to(find_next_sync_point());  // positions of all; predicted state of inactive gas
    update_domain();                   // particle exchange, re-decomposition when due
    compute_density();                 // density loop for the active gas
    assign_time_steps();               // new steps of the active particles
    compute_hydro_forces();            // pair impulses (second and first half-kicks), wake-ups
    finish_step();                     // close the step: synchronised state of the active
    log_step();                        // progress line, info.txt, cpu.txt, energy.txt
  }
  close_segment();  // the snapshot at TimeMax
  if constexpr (config::kHydro == config::HydroKind::MFM) report_mfm_counters(true);
  log::info("END: reached TimeMax = " + std::to_string(settings_.time_max) + " after " +
            std::to_string(step_) + " steps");
}

}  // namespace gadfly
