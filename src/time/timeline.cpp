#include "gadfly/time/timeline.hpp"

#include <cmath>

namespace gadfly::time {

Timeline::Timeline(double t_begin, double t_end)
    : t_begin_(t_begin), dt_base_((t_end - t_begin) / static_cast<double>(kTimelineEnd)) {}

IntTime Timeline::tick_of(double t) const {
  if (dt_base_ <= 0) return 0;
  const double x = std::nearbyint((t - t_begin_) / dt_base_);
  if (x <= 0) return 0;
  if (x >= static_cast<double>(kTimelineEnd)) return kTimelineEnd;
  return static_cast<IntTime>(x);
}

int Timeline::bin_for_step(double dt) const {
  if (dt_base_ <= 0) return kMaxBin;
  int bin = kMaxBin;
  while (bin > 1 && step_of_bin(bin) > dt) --bin;
  return bin;
}

int Timeline::aligned_bin(IntTime ti, int wanted) {
  int bin = wanted;
  while (bin > 1 && (ti & ((IntTime(1) << bin) - 1)) != 0) --bin;
  return bin;
}

}  // namespace gadfly::time
