/// @file pair_schedule.hpp  The time interval a pair interaction pays for at a sync point, so
/// that impulses applied to both particles tile time exactly whatever their bins, including
/// wake-ups (numerics.md 5.4, mode C: prepaid half-steps settled against the new schedule).
///
/// A pair is evaluated at every sync point at which either member is active. An inactive
/// partner woken during the evaluations at T_n ends its step at the next sync point; the pairs
/// of T_n still see its old end, and later evaluations settle the difference. At T_n it pays
/// from T_paid (how far its previous evaluation prepaid, known from both particles' schedules
/// as they stood then) to T_n + tau_next / 2, half of the coming pair interval: the two KDK
/// half-kicks of the pair. With equal steps dt the weight is dt; on the first step dt/2; at the
/// end of a timeline segment (tau_next = 0) only the arrears.
#pragma once

#include <algorithm>

#include "gadfly/base/types.hpp"
#include "gadfly/particles/particle_store.hpp"
#include "gadfly/time/timeline.hpp"

namespace gadfly::time {

/// One particle's schedule as the pair weight needs it (integer ticks).
struct StepSchedule {
  IntTime begin = 0;      ///< start of the current step (its last activity)
  IntTime end_sched = 0;  ///< end of the current step as scheduled at begin
  IntTime wake = -1;      ///< tick at which the step was cut short, or -1 (the cut takes effect
                          ///< after the pairs of that tick: they were evaluated with end_sched)
  IntTime end = 0;        ///< current end of the step (end_sched unless woken)
  IntTime end_new = 0;    ///< end of the next step if active now, else end

  /// End of the step as the pair evaluations at tick t knew it: a wake-up decided during the
  /// evaluations at tick `wake` applies to the later ones only.
  IntTime end_known_at(IntTime t) const { return wake >= 0 && t > wake ? end : end_sched; }
};

/// The schedule of particle i as its columns hold it (shared by the SPH and MFM pair loops).
inline StepSchedule schedule_of(const particles::ParticleStore& p, std::size_t i) {
  StepSchedule s;
  s.begin = p.ti_begin[i];
  s.end_sched = step_end(p.ti_begin[i], p.time_bin[i]);
  s.wake = p.ti_wake[i];
  s.end = p.ti_end[i];
  s.end_new = p.ti_end_new[i];
  return s;
}

/// Weight of a pair evaluated at tick now, in units of half a tick: the impulse is
/// F * weight2 * tick / 2, of which prepaid2 * tick / 2 lies beyond now.
struct PairWeight {
  IntTime weight2 = 0;   ///< 2 x (now + tau_next/2 - T_paid)
  IntTime prepaid2 = 0;  ///< tau_next, the part beyond now (x 2 / 2)
};

/// Pair weight at tick now for particles with schedules a and b (numerics.md 5.4 mode C).
inline PairWeight pair_weight(const StepSchedule& a, const StepSchedule& b, IntTime now) {
  const IntTime prev = std::max(a.begin, b.begin);  // the pair's previous evaluation
  const IntTime paid_end = std::min(a.end_known_at(prev), b.end_known_at(prev));
  const IntTime tau_next = std::min(a.end_new, b.end_new) - now;
  PairWeight w;
  // 2 (now + tau/2 - (prev + (paid_end - prev)/2)), kept in integers: exact on 64 bits.
  w.weight2 = 2 * now + tau_next - prev - paid_end;
  w.prepaid2 = tau_next;
  return w;
}

}  // namespace gadfly::time
