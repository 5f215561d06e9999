#include "gadfly/log/log_files.hpp"

#include <cstdio>

#include "gadfly/core/error.hpp"

namespace gadfly::log {
namespace {
std::ofstream open_log(const std::string& dir, const char* name) {
  std::ofstream f(dir + "/" + name, std::ios::trunc);
  if (!f) throw InputError(dir + "/" + name + ": cannot open log file for writing");
  return f;
}
}  // namespace

LogFiles::LogFiles(const std::string& output_dir, bool is_root, const Timers& timers)
    : root_(is_root) {
  if (!root_) return;
  info_ = open_log(output_dir, "info.txt");
  cpu_ = open_log(output_dir, "cpu.txt");
  domain_ = open_log(output_dir, "domain.txt");
  info_ << "# Sync-Point, Time, Redshift, Systemstep, Nsync-all, Nsync-hyd\n";
  cpu_ << "# Step, Time, CPUs, then per phase: name seconds-this-step seconds-total percent\n";
  domain_ << "# Step Time max/mean(count) max/mean(cost)\n";
}

void LogFiles::info(const StepInfo& s) {
  if (!root_) return;
  char buf[256];
  std::snprintf(buf, sizeof buf, "Sync-Point %lld, Time: %.10g, Redshift: 0, Systemstep: %.6e, "
                "Nsync-all: %lld, Nsync-hyd: %lld\n", s.step, s.time, s.dt, s.active, s.active_gas);
  info_ << buf << std::flush;
}

void LogFiles::cpu(const StepInfo& s, const Timers& timers, int ranks) {
  if (!root_) return;
  double total = 0;
  for (std::size_t p = 0; p < timers.phases().size(); ++p) total += timers.total_seconds(p);
  char buf[256];
  std::snprintf(buf, sizeof buf, "Step %lld, Time: %.10g, CPUs: %d\n", s.step, s.time, ranks);
  cpu_ << buf;
  for (std::size_t p = 0; p < timers.phases().size(); ++p) {
    std::snprintf(buf, sizeof buf, "  %-14s %12.6f %12.3f %6.2f%%\n", timers.phases()[p].c_str(),
                  timers.step_seconds(p), timers.total_seconds(p),
                  total > 0 ? 100.0 * timers.total_seconds(p) / total : 0.0);
    cpu_ << buf;
  }
  cpu_ << std::flush;
}

void LogFiles::domain(long long step, double time, double count_ratio, double cost_ratio) {
  if (!root_) return;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%lld %.10g %.4f %.4f\n", step, time, count_ratio, cost_ratio);
  domain_ << buf << std::flush;
}

std::string progress_line(const StepInfo& s) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "Step %6lld  t=%-12.6g dt=%-11.4e active=%-10lld bins=%d..%d (%d)  "
                "wall=%.3fs total=%.1fs left~%.1fs",
                s.step, s.time, s.dt, s.active, s.lowest_bin, s.highest_bin, s.occupied_bins,
                s.step_wall, s.total_wall, s.remaining_wall);
  return buf;
}

}  // namespace gadfly::log
