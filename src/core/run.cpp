// The main loop: one iteration per sync point of the integer timeline (DESIGN.md section 1).
#include "gadfly/core/simulation.hpp"
#include "gadfly/log/logger.hpp"

namespace gadfly {

void Simulation::begin_run() {
  update_domain();          // Peano-Hilbert decomposition, balanced by cost
  start_segment(settings_.time_begin);
  compute_density();        // h, rho, Omega, div v, curl v for all gas
  assign_time_steps();      // every particle starts a step at TimeBegin
  // The snapshot at TimeBegin holds Density and SmoothingLength of the first density loop.
  if (schedule_->time_of(0) == settings_.time_begin || settings_.time_max == settings_.time_begin)
    write_snapshot();
  log_step(0);
}

void Simulation::run() {
  while (true) {
    if (at_segment_end()) {  // all particles are synchronised at an output time or TimeMax
      close_segment();       // snapshot if due; the next segment starts here
      if (current_time() >= settings_.time_max) break;
    }
    const IntTime ti_old = ti_current_;
    const IntTime ti_next = find_next_sync_point();
    drift_to(ti_next);       // positions of all particles (predicted hydro state later)
    update_domain();         // particle exchange after the drift, re-decomposition when due
    compute_density();       // density loop for the active gas
    assign_time_steps();     // new steps (and first half-kicks, with forces) for the active
    log_step(ti_old);        // progress line, info.txt, cpu.txt
  }
  log::info("END: reached TimeMax = " + std::to_string(settings_.time_max) + " after " +
            std::to_string(step_) + " steps");
}

}  // namespace gadfly
