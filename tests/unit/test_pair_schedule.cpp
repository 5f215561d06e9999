// Pair weights of numerics.md 5.4 (mode C): over any sequence of bins and wake-ups, the
// intervals a pair pays for tile time exactly — after each evaluation at T with next pair
// interval tau the pair has paid up to T + tau/2, and at the end of the timeline up to the end.
#include <gtest/gtest.h>

#include <random>

#include "gadfly/time/pair_schedule.hpp"

using gadfly::IntTime;
using gadfly::time::pair_weight;
using gadfly::time::StepSchedule;

TEST(PairSchedule, WeightsTileTimeWithBinsAndWakeUps) {
  const IntTime kEnd = IntTime(1) << 12;
  std::mt19937 rng(11);
  long long wakeups = 0;
  for (int trial = 0; trial < 200; ++trial) {
    StepSchedule a, b;  // zero-length steps ending at tick 0: both active there
    IntTime now = 0;
    long long paid2 = 0;  // twice the interval paid so far
    for (;;) {
      const bool a_active = a.end == now, b_active = b.end == now;
      ASSERT_TRUE(a_active || b_active);
      // New steps of the active particles: a random bin aligned with now (none at the end).
      auto new_end = [&]() {
        if (now == kEnd) return now;
        int bin = std::uniform_int_distribution<int>(1, 7)(rng);
        while (now % (IntTime(1) << bin) != 0) --bin;
        return now + (IntTime(1) << bin);
      };
      a.end_new = a_active ? new_end() : a.end;
      b.end_new = b_active ? new_end() : b.end;
      const auto w = pair_weight(a, b, now);
      paid2 += w.weight2;
      // Invariant: the pair has paid up to now + tau_next / 2, never more, never less.
      ASSERT_EQ(paid2, 2 * now + w.prepaid2) << "trial " << trial << " at tick " << now;
      if (now == kEnd) break;
      // Sometimes the active particle wakes its inactive partner during the evaluation; the
      // partner then ends its step at the next sync point (numerics.md 5.5, GIZMO's choice).
      // The next sync point is at most the active particle's new end (here: a random earlier
      // sync of the rest of the system, aligned to a power of two).
      StepSchedule* inactive = a_active && !b_active ? &b : (!a_active && b_active ? &a : nullptr);
      if (inactive && rng() % 3 == 0) {
        const StepSchedule& act = inactive == &a ? b : a;
        IntTime next = act.end_new;
        const IntTime span = next - now;
        if (span > 1 && rng() % 2) next = now + span / 2;  // another particle syncs earlier
        if (inactive->end > next) {
          inactive->wake = now;
          inactive->end = inactive->end_new = next;
          ++wakeups;
        }
      }
      for (StepSchedule* s : {&a, &b})
        if (s->end == now) {  // close the step of an active particle
          s->begin = now;
          s->end_sched = s->end = s->end_new;
          s->wake = -1;
        }
      now = std::min(a.end, b.end);
    }
    EXPECT_EQ(paid2, 2 * kEnd) << "trial " << trial;
  }
  EXPECT_GT(wakeups, 100);  // the trials did exercise wake-ups
}

TEST(PairSchedule, EqualStepsGiveTheFusedKick) {
  StepSchedule a, b;
  a.begin = b.begin = 64;
  a.end_sched = a.end = b.end_sched = b.end = 128;
  a.end_new = b.end_new = 192;
  const auto w = pair_weight(a, b, 128);
  EXPECT_EQ(w.weight2, 2 * 64);  // dt_old/2 + dt_new/2 = 64 ticks
  EXPECT_EQ(w.prepaid2, 64);     // dt_new/2 beyond now (times 2)
}
