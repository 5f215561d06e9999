#include "gadfly/log/log_files.hpp"

#include <cstdio>
#include <filesystem>

#include "gadfly/base/error.hpp"

namespace gadfly::log {
namespace {
constexpr std::array<const char*, 5> kNames = {"info.txt", "cpu.txt", "domain.txt", "timebins.txt",
                                               "energy.txt"};

std::ofstream open_log(const std::string& dir, const char* name, const std::int64_t* resume) {
  const std::string path = dir + "/" + name;
  if (resume) {  // cut back to the length at the restart point, then append
    std::error_code ec;
    if (!std::filesystem::exists(path) ||
        std::filesystem::file_size(path) < std::uintmax_t(*resume))
      throw InputError(
          path + ": log file missing or shorter (" +
          std::to_string(std::filesystem::exists(path) ? std::filesystem::file_size(path) : 0) +
          " bytes) than when the restart files were written (" + std::to_string(*resume) +
          " bytes)");
    std::filesystem::resize_file(path, std::uintmax_t(*resume), ec);
    if (ec) throw InputError(path + ": cannot cut the log file back: " + ec.message());
  }
  std::ofstream f(path, resume ? std::ios::app : std::ios::trunc);
  if (!f) throw InputError(path + ": cannot open log file for writing");
  return f;
}
}  // namespace

LogFiles::LogFiles(const std::string& output_dir, bool is_root, const Timers& timers,
                   double flush_interval, const std::vector<std::int64_t>* resume)
    : root_(is_root), flush_interval_(flush_interval), last_flush_(wall_seconds()) {
  if (!root_) return;
  if (resume && resume->size() != kNames.size())
    throw InputError(output_dir + ": the restart files hold " + std::to_string(resume->size()) +
                     " log lengths, expected " + std::to_string(kNames.size()));
  const auto f = files();
  for (std::size_t k = 0; k < kNames.size(); ++k)
    *f[k] = open_log(output_dir, kNames[k], resume ? &(*resume)[k] : nullptr);
  if (resume) return;  // the headers are there already
  timebins_ << "# per sync point: a header line, then per occupied bin: bin, particles, gas, "
               "dt of the bin, active ('X' = active, '<' = highest active)\n";
  energy_ << "# time E_total E_kinetic E_thermal p_x p_y p_z mass E_potential";
  for (int t = 0; t < kNumTypes; ++t)
    energy_ << " E_kinetic_" << t << " E_thermal_" << t << " E_potential_" << t;
  energy_ << "\n";
  info_ << "# Sync-Point, Time, Redshift, Systemstep, Nsync-all, Nsync-hyd\n";
  cpu_ << "# Step, Time, CPUs, then per phase: name seconds-this-step seconds-total percent\n";
  domain_ << "# Step Time max/mean(count) max/mean(cost)\n";
}

std::vector<std::int64_t> LogFiles::existing_sizes(const std::string& output_dir) {
  std::vector<std::int64_t> out;
  for (const char* name : kNames) {
    std::error_code ec;
    const auto n = std::filesystem::file_size(output_dir + "/" + name, ec);
    if (ec) return {};
    out.push_back(static_cast<std::int64_t>(n));
  }
  return out;
}

std::vector<std::int64_t> LogFiles::sizes() {
  std::vector<std::int64_t> out(kNames.size(), 0);
  if (!root_) return out;
  const auto f = files();
  for (std::size_t k = 0; k < f.size(); ++k) {
    f[k]->flush();
    out[k] = static_cast<std::int64_t>(f[k]->tellp());
  }
  return out;
}

void LogFiles::flush_if_due() {
  const double now = wall_seconds();
  if (flush_interval_ > 0 && now - last_flush_ < flush_interval_) return;
  for (std::ofstream* f : files()) f->flush();
  last_flush_ = now;
}

void LogFiles::info(const StepInfo& s) {
  if (!root_) return;
  char buf[256];
  // GADGET: the redshift 1/a - 1 in comoving runs, 0 otherwise.
  std::snprintf(buf, sizeof buf,
                "Sync-Point %lld, Time: %.10g, Redshift: %.10g, Systemstep: %.6e, "
                "Nsync-all: %lld, Nsync-hyd: %lld\n",
                s.step, s.time, s.comoving ? 1.0 / s.time - 1.0 : 0.0, s.dt, s.active,
                s.active_gas);
  info_ << buf;
  flush_if_due();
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
  flush_if_due();
}

void LogFiles::domain(long long step, double time, double count_ratio, double cost_ratio) {
  if (!root_) return;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%lld %.10g %.4f %.4f\n", step, time, count_ratio, cost_ratio);
  domain_ << buf;
  flush_if_due();
}

void LogFiles::timebins(const StepInfo& s, const std::vector<long long>& all,
                        const std::vector<long long>& gas, const std::vector<long long>& active,
                        double tick_length) {
  if (!root_) return;
  char buf[200];
  std::snprintf(buf, sizeof buf, "Sync-Point %lld, Time: %.10g, Systemstep: %.6e\n", s.step, s.time,
                s.dt);
  timebins_ << buf;
  int highest = -1;
  for (std::size_t b = 0; b < all.size(); ++b)
    if (active[b]) highest = static_cast<int>(b);
  for (std::size_t b = all.size(); b-- > 0;) {
    if (!all[b]) continue;
    const char mark = static_cast<int>(b) == highest ? '<' : (active[b] ? 'X' : ' ');
    std::snprintf(buf, sizeof buf, " %c  bin=%2zu %12lld %12lld  dt=%.6e\n", mark, b, all[b],
                  gas[b], b == 0 ? 0.0 : tick_length * double(1LL << b));
    timebins_ << buf;
  }
  flush_if_due();
}

void LogFiles::energy(const EnergyTotals& e) {
  if (!root_) return;
  double kin = 0, th = 0, pot = 0;
  for (int t = 0; t < kNumTypes; ++t) {
    kin += e.kinetic[t];
    th += e.thermal[t];
    pot += e.potential[t];
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.12g %.15e %.15e %.15e %.15e %.15e %.15e %.15e %.15e", e.time,
                kin + th + pot, kin, th, e.momentum[0], e.momentum[1], e.momentum[2], e.mass, pot);
  energy_ << buf;
  for (int t = 0; t < kNumTypes; ++t) {
    std::snprintf(buf, sizeof buf, " %.15e %.15e %.15e", e.kinetic[t], e.thermal[t],
                  e.potential[t]);
    energy_ << buf;
  }
  energy_ << '\n';
  flush_if_due();
}

std::string progress_line(const StepInfo& s) {
  char buf[320];
  if (s.comoving) {
    std::snprintf(buf, sizeof buf,
                  "Step %6lld  a=%-10.6g z=%-9.4g dlna=%-11.4e active=%-10lld bins=%d..%d (%d) "
                  "woken=%lld  wall=%.3fs total=%.1fs left~%.1fs",
                  s.step, s.time, 1.0 / s.time - 1.0, s.dt, s.active, s.lowest_bin, s.highest_bin,
                  s.occupied_bins, s.wake_ups, s.step_wall, s.total_wall, s.remaining_wall);
    return buf;
  }
  std::snprintf(buf, sizeof buf,
                "Step %6lld  t=%-12.6g dt=%-11.4e active=%-10lld bins=%d..%d (%d) woken=%lld  "
                "wall=%.3fs total=%.1fs left~%.1fs",
                s.step, s.time, s.dt, s.active, s.lowest_bin, s.highest_bin, s.occupied_bins,
                s.wake_ups, s.step_wall, s.total_wall, s.remaining_wall);
  return buf;
}

}  // namespace gadfly::log
