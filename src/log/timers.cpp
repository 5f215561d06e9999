#include "gadfly/log/timers.hpp"

#include <sys/resource.h>

namespace gadfly::log {

Timers::Timers(std::vector<std::string> phases)
    : names_(std::move(phases)), step_(names_.size(), 0.0), total_(names_.size(), 0.0) {}

void Timers::start(std::size_t p) {
  stop();
  running_ = static_cast<int>(p);
  since_ = std::chrono::steady_clock::now();
}

void Timers::stop() {
  if (running_ < 0) return;
  const double dt =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - since_).count();
  step_[running_] += dt;
  total_[running_] += dt;
  note_peak(std::size_t(running_));
  running_ = -1;
}

void Timers::note_peak(std::size_t p) {
  const double m = peak_resident_mb();  // getrusage: about a microsecond
  if (m > peak_mb_) {
    peak_mb_ = m;
    peak_phase_ = static_cast<int>(p);
  }
}

void Timers::new_step() {
  for (double& s : step_) s = 0.0;
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double peak_resident_mb() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return static_cast<double>(r.ru_maxrss) / 1024.0;  // Linux: kB
}

}  // namespace gadfly::log
