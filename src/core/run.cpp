// The main loop: one iteration per sync point of the integer timeline (DESIGN.md section 1).
#include <algorithm>
#include <cmath>
#include <filesystem>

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
  const bool at_begin =
      schedule_->time_of(0) == settings_.time_begin || settings_.time_max == settings_.time_begin;
  if (at_begin && run_.last_snapshot_time != settings_.time_begin)  // RestartFlag 2: written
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
      close_segment();       // snapshot if due; the next segment starts here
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
    check_memory();                    // MaxMemSize
    if (run_control()) return;         // restart files; stop file, TimeLimitCPU
  }
  if (run_.floor_events > 0)
    log::info("FLOOR: run total " + std::to_string(run_.floor_events) +
              " particle(s) raised to u_min, energy added " + log::format_g(run_.floor_energy, 17));
  close_segment();  // the snapshot at TimeMax
  if (settings_.any_frozen())
    log::info("FROZEN: the frozen particles absorbed kinetic energy " +
              log::format_g(run_.frozen_work, 10) + " in total");
  scheme_.report_run();
  entropy_switch_.report_run();
  report_gravity();
  report_memory();
  log::info("END: reached TimeMax = " + std::to_string(settings_.time_max) + " after " +
            std::to_string(run_.step) + " steps");
}

namespace {
/// One rank's memory figures (MaxMemSize, the MEMORY line).
struct RankMemory {
  double peak_mb;
  long long particles;
  int phase;  // index in the timers' phases of the phase in which the peak last grew (-1: none)
};
}  // namespace

void Simulation::check_memory() {
  // One collective per step, only with a limit: every rank's peak and the phase it grew in.
  if (settings_.max_mem_size_mb <= 0) return;
  const int phase = timers_.peak_phase();
  const auto all = comm_.allgather(RankMemory{std::max(timers_.peak_mb(), log::peak_resident_mb()),
                                              (long long)particles_.size(), phase});
  std::size_t worst = 0;
  for (std::size_t r = 1; r < all.size(); ++r)
    if (all[r].peak_mb > all[worst].peak_mb) worst = r;
  const RankMemory& m = all[worst];
  if (m.peak_mb <= double(settings_.max_mem_size_mb)) return;
  const std::string in_phase =
      m.phase >= 0 ? "in phase '" + timers_.phases()[std::size_t(m.phase)] + "'" : "at start-up";
  throw RunError("MaxMemSize: rank " + std::to_string(worst) + "'s peak resident memory reached " +
                 log::format_g(m.peak_mb, 4) + " MB " + in_phase + " of step " +
                 std::to_string(run_.step) + " (" + std::to_string(m.particles) + " particles, " +
                 log::format_g(m.peak_mb * 1048576.0 / double(std::max(m.particles, 1LL)), 4) +
                 " bytes each), above MaxMemSize = " + std::to_string(settings_.max_mem_size_mb) +
                 " MB: raise MaxMemSize or run on more ranks");
}

void Simulation::report_memory() {
  std::size_t bytes_all = 0, bytes_gas = 0;  // the particle store's own bytes per particle
  particles_.for_each_column([&](const char*, auto& c) {
    bytes_all += sizeof(typename std::decay_t<decltype(c)>::value_type);
  });
  particles_.for_each_gas_column([&](const char*, auto& c) {
    bytes_gas += sizeof(typename std::decay_t<decltype(c)>::value_type);
  });
  const auto all =
      comm_.allgather(RankMemory{log::peak_resident_mb(), (long long)particles_.size(), -1});
  double lo = HUGE_VAL, hi = 0, per_lo = HUGE_VAL, per_hi = 0;
  for (const RankMemory& m : all) {
    lo = std::min(lo, m.peak_mb);
    hi = std::max(hi, m.peak_mb);
    const double per = m.peak_mb * 1048576.0 / double(std::max(m.particles, 1LL));
    per_lo = std::min(per_lo, per);
    per_hi = std::max(per_hi, per);
  }
  log::info("MEMORY: peak resident memory per rank " + log::format_g(lo, 4) + " to " +
            log::format_g(hi, 4) + " MB, " + log::format_g(per_lo, 4) + " to " +
            log::format_g(per_hi, 4) + " bytes per local particle (the particle store holds " +
            std::to_string(bytes_all) + " bytes per particle and " + std::to_string(bytes_gas) +
            " more per gas particle)");
}

bool Simulation::run_control() {
  // Rank 0 decides for all (GADGET-4's conventions): a file `stop` in OutputDir ends the run
  // with restart files, a file `restart` writes them and goes on (both files are removed);
  // restart files are also due every CpuTimeBetRestartFile seconds and, with a stop, at 85 % of
  // TimeLimitCPU, which leaves time to write them.
  long long decision[2] = {0, 0};  // write restart files, stop
  std::string why;
  if (comm_.is_root()) {
    namespace fs = std::filesystem;
    const fs::path dir(settings_.output_dir);
    std::error_code ec;
    const double now = log::wall_seconds();
    if (fs::exists(dir / "stop", ec)) {
      fs::remove(dir / "stop", ec);
      decision[0] = decision[1] = 1;
      why = "the file " + (dir / "stop").string();
    } else if (now - wall_start_ >= 0.85 * settings_.time_limit_cpu) {
      decision[0] = decision[1] = 1;
      why = "TimeLimitCPU: " + log::format_g(now - wall_start_, 4) + " s of " +
            log::format_g(settings_.time_limit_cpu, 6) + " s used (85 % reached)";
    } else if (fs::exists(dir / "restart", ec)) {
      fs::remove(dir / "restart", ec);
      decision[0] = 1;
      why = "the file " + (dir / "restart").string();
    } else if (settings_.cpu_time_bet_restart_file > 0 &&
               now - last_restart_wall_ >= settings_.cpu_time_bet_restart_file) {
      decision[0] = 1;
      why =
          "CpuTimeBetRestartFile = " + log::format_g(settings_.cpu_time_bet_restart_file, 6) + " s";
    }
  }
  comm_.broadcast(decision);
  if (decision[0]) write_restart_files(why);
  if (!decision[1]) return false;
  report_memory();
  log::info("END: stopped by " + why + " at time " + log::format_g(current_time(), 10) + " after " +
            std::to_string(run_.step) +
            " steps, before TimeMax = " + log::format_g(settings_.time_max, 10) +
            "; continue with: gadfly " + settings_.parameter_file + " 1");
  return true;
}

}  // namespace gadfly
