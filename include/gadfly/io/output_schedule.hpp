/// @file output_schedule.hpp  When snapshots are due: regular spacing from TimeOfFirstSnapshot
/// and TimeBetSnapshot, or an output list file (formats.md 2.2). Snapshot numbers count from 0.
///
/// Times are exact functions of the output number (first + k * between, or first * between^k in
/// comoving runs), never accumulated sums, so output 1000 does not drift. The run loop maps the
/// times onto its integer timeline.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace gadfly::io {

/// The output times of a run.
class OutputSchedule {
 public:
  /// Regular outputs at first + k * between (or first * between^k if multiplicative, as GADGET
  /// does in comoving runs) for every k whose time lies in [time_begin, time_max]. Throws
  /// InputError for between <= 0 (<= 1 if multiplicative) or time_max < time_begin.
  static OutputSchedule regular(double time_of_first, double time_between, double time_begin,
                                double time_max, bool multiplicative = false);
  /// Outputs from a list file: one time per line, '%' or '#' start comments, an optional
  /// integer flag may follow the time. Errors name file:line.
  static OutputSchedule from_list(const std::string& path, double time_begin, double time_max);

  /// Time of output number k (k >= 0); k-th entry of the list, or the regular formula.
  double time_of(int k) const;
  /// Number of outputs in [time_begin, time_max] (counted from number 0).
  int count() const;
  /// Earliest output time strictly after t, if any is left before time_max.
  std::optional<double> next_after(double t) const;
  /// Number of the earliest output strictly after t.
  std::optional<int> next_index_after(double t) const;
  /// Number of the earliest output at or after t (an output exactly at TimeBegin is written).
  std::optional<int> first_index_at_or_after(double t) const;
  /// Flag column of the output list for output k (1 when not given or regular spacing).
  int flag_of(int k) const;

 private:
  bool from_list_ = false;
  bool multiplicative_ = false;
  double first_ = 0, between_ = 0, begin_ = 0, max_ = 0;
  int first_k_ = 0;  // regular: smallest k with time >= time_begin
  int count_ = 0;
  std::vector<double> times_;
  std::vector<int> flags_;
  double raw_time(int k) const;
};

}  // namespace gadfly::io
