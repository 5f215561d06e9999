/// @file timers.hpp  Wall-clock timers per phase, for cpu.txt (GADGET-4 style).
#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace gadfly::log {

/// Accumulates wall-clock seconds per named phase, per step and since the start.
class Timers {
 public:
  /// Names of the phases, in the order cpu.txt lists them.
  explicit Timers(std::vector<std::string> phases);
  /// Start timing phase p (stops the running one, if any).
  void start(std::size_t p);
  /// Stop the running phase.
  void stop();
  /// Seconds of phase p in the current step.
  double step_seconds(std::size_t p) const { return step_[p]; }
  /// Seconds of phase p since the start.
  double total_seconds(std::size_t p) const { return total_[p]; }
  /// Add seconds measured elsewhere to phase p (e.g. a sub-phase timed inside a module).
  void add(std::size_t p, double seconds) {
    step_[p] += seconds;
    total_[p] += seconds;
    note_peak(p);
  }
  /// Forget the per-step values (call after logging a step).
  void new_step();
  /// Phase names.
  const std::vector<std::string>& phases() const { return names_; }
  /// This process's peak resident memory in MB as last seen at the end of a phase, and the
  /// index of the phase in which it last grew (-1 before any): MaxMemSize names that phase.
  double peak_mb() const { return peak_mb_; }
  int peak_phase() const { return peak_phase_; }
  /// Every phase's total seconds, and back (restart files; false if the count differs).
  const std::vector<double>& totals() const { return total_; }
  bool restore_totals(const std::vector<double>& t) {
    if (t.size() != total_.size()) return false;
    total_ = t;
    return true;
  }

 private:
  std::vector<std::string> names_;
  std::vector<double> step_, total_;
  void note_peak(std::size_t p);

  int running_ = -1;
  double peak_mb_ = 0;
  int peak_phase_ = -1;
  std::chrono::steady_clock::time_point since_;
};

/// Scoped timing of one phase.
class ScopedTimer {
 public:
  /// Start phase p; stop it when the scope ends.
  ScopedTimer(Timers& t, std::size_t p) : t_(t) { t_.start(p); }
  ~ScopedTimer() { t_.stop(); }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  Timers& t_;
};

/// Seconds since an arbitrary fixed point (monotonic).
double wall_seconds();
/// Peak resident memory of this process in MB (getrusage), for MaxMemSize.
double peak_resident_mb();

}  // namespace gadfly::log
