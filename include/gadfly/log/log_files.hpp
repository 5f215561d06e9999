/// @file log_files.hpp  The GADGET-4-style text logs in OutputDir: info.txt, cpu.txt,
/// domain.txt (energy.txt and timebins.txt arrive with the hydro schemes). Rank 0 writes;
/// every file starts with a comment line naming its columns.
#pragma once

#include <array>
#include <fstream>
#include <string>
#include <vector>

#include "gadfly/base/types.hpp"
#include "gadfly/log/timers.hpp"

namespace gadfly::log {

/// Statistics of one sync point for info.txt and the progress line.
struct StepInfo {
  long long step = 0;        ///< sync-point number
  double time = 0;           ///< time after the step
  double dt = 0;             ///< system step
  long long active = 0;      ///< active particles (all types)
  long long active_gas = 0;  ///< active gas particles
  long long wake_ups = 0;    ///< neighbours woken at this sync point
  int lowest_bin = 0, highest_bin = 0, occupied_bins = 0;
  double step_wall = 0, total_wall = 0, remaining_wall = 0;  ///< seconds
  bool comoving = false;  ///< time is the scale factor a, dt the step in ln a (GADGET's a=, z=)
};

/// The energies of one energy.txt entry, per particle type.
struct EnergyTotals {
  double time = 0;
  std::array<double, kNumTypes> kinetic{};    ///< sum m v^2 / 2
  std::array<double, kNumTypes> thermal{};    ///< sum m u (gas)
  std::array<double, kNumTypes> potential{};  ///< 1/2 sum m phi_self + sum m phi_external
  Vec3 momentum{0, 0, 0};
  double mass = 0;
};

/// Opens (truncates) the log files in output_dir on rank 0; a no-op on other ranks.
class LogFiles {
 public:
  /// Open the files; is_root selects whether this rank writes. The files are flushed to disk at
  /// most every flush_interval wall-clock seconds (FlushCpuTimeDiff; 0 = after every line) and
  /// always when the object is destroyed.
  /// resume: the files' lengths when the restart files were written (sizes()): each file is cut
  /// back to its length and appended to, so a resumed run's logs equal an uninterrupted run's
  /// even where the run that wrote the restart files went on before it was killed.
  LogFiles(const std::string& output_dir, bool is_root, const Timers& timers,
           double flush_interval = 0, const std::vector<std::int64_t>* resume = nullptr);
  /// Flush every file and return their lengths in bytes (rank 0; zeros elsewhere).
  std::vector<std::int64_t> sizes();
  /// The lengths of the log files in output_dir if all exist (to append to them), else empty.
  static std::vector<std::int64_t> existing_sizes(const std::string& output_dir);
  /// Append a line to info.txt.
  void info(const StepInfo& s);
  /// Append the timers of this step to cpu.txt.
  void cpu(const StepInfo& s, const Timers& timers, int ranks);
  /// Append the occupied time bins of this sync point to timebins.txt (counts per bin, all and
  /// gas, with the active bins marked).
  void timebins(const StepInfo& s, const std::vector<long long>& all,
                const std::vector<long long>& gas, const std::vector<long long>& active,
                double tick_length);
  /// Append a line to energy.txt: time, energies, momentum, mass.
  void energy(const EnergyTotals& e);
  /// Append a line to domain.txt.
  void domain(long long step, double time, double max_over_mean_count, double max_over_mean_cost);

 private:
  void flush_if_due();

  bool root_;
  double flush_interval_ = 0, last_flush_ = 0;
  std::ofstream info_, cpu_, domain_, timebins_, energy_;
  /// The files in a fixed order (sizes(), resume).
  std::array<std::ofstream*, 5> files() { return {&info_, &cpu_, &domain_, &timebins_, &energy_}; }
};

/// The progress line printed once per step on stdout.
std::string progress_line(const StepInfo& s);

}  // namespace gadfly::log
