#include "gadfly/io/output_schedule.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "gadfly/base/error.hpp"

namespace gadfly::io {
namespace {

constexpr long long kMaxOutputs = 100000000;  // guard against a TimeBetSnapshot typo
constexpr double kTimeTolerance = 1e-12;      // relative slack so TimeMax itself is an output

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

bool parse_double(const std::string& s, double& out) {
  errno = 0;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && errno != ERANGE && std::isfinite(out);
}

bool parse_int(const std::string& s, int& out) {
  errno = 0;
  char* end = nullptr;
  long v = std::strtol(s.c_str(), &end, 10);
  out = static_cast<int>(v);
  return end != s.c_str() && *end == '\0' && errno != ERANGE && v == out;
}

}  // namespace

double OutputSchedule::raw_time(int k) const {
  // Multiplication, not accumulation: output k is exact whatever k is.
  return multiplicative_ ? first_ * std::pow(between_, k) : first_ + k * between_;
}

OutputSchedule OutputSchedule::regular(double time_of_first, double time_between, double time_begin,
                                       double time_max, bool multiplicative) {
  if (!std::isfinite(time_of_first) || !std::isfinite(time_between) || !std::isfinite(time_begin) ||
      !std::isfinite(time_max))
    throw InputError("TimeOfFirstSnapshot, TimeBetSnapshot, TimeBegin and TimeMax must be finite");
  if (time_max < time_begin)
    throw InputError("TimeMax = " + fmt(time_max) +
                     " is smaller than TimeBegin = " + fmt(time_begin));
  if (multiplicative && !(time_between > 1))
    throw InputError("TimeBetSnapshot = " + fmt(time_between) +
                     "; in comoving runs it is the factor between outputs and must be > 1");
  if (multiplicative && !(time_of_first > 0))
    throw InputError("TimeOfFirstSnapshot = " + fmt(time_of_first) +
                     "; in comoving runs it is a scale factor and must be > 0");
  if (!multiplicative && !(time_between > 0))
    throw InputError("TimeBetSnapshot = " + fmt(time_between) + "; expected > 0");
  OutputSchedule s;
  s.multiplicative_ = multiplicative;
  s.first_ = time_of_first;
  s.between_ = time_between;
  s.begin_ = time_begin;
  s.max_ = time_max;
  const double tol = kTimeTolerance * std::max({std::abs(time_max), std::abs(time_begin),
                                                multiplicative ? 0.0 : time_between});
  // Estimate k from the formula, then correct by +-1 against the exact times.
  auto estimate = [&](double t) {
    double k = multiplicative ? std::log(t / time_of_first) / std::log(time_between)
                              : (t - time_of_first) / time_between;
    if (!(k < static_cast<double>(kMaxOutputs))) k = static_cast<double>(kMaxOutputs);
    return static_cast<long long>(std::floor(std::max(k, -1.0)));
  };
  long long k0 = std::max(0LL, estimate(time_begin));
  while (k0 > 0 && s.raw_time(static_cast<int>(k0 - 1)) >= time_begin - tol) --k0;
  while (k0 < kMaxOutputs && s.raw_time(static_cast<int>(k0)) < time_begin - tol) ++k0;
  if (time_max + tol < s.raw_time(static_cast<int>(k0))) {
    s.first_k_ = static_cast<int>(k0);
    s.count_ = 0;
    return s;
  }
  long long k1 = std::max(k0, estimate(time_max));
  if (k1 - k0 >= kMaxOutputs)
    throw InputError("TimeBetSnapshot = " + fmt(time_between) + " gives more than " +
                     std::to_string(kMaxOutputs) + " outputs between TimeBegin and TimeMax");
  while (k1 > k0 && s.raw_time(static_cast<int>(k1)) > time_max + tol) --k1;
  while (s.raw_time(static_cast<int>(k1 + 1)) <= time_max + tol) ++k1;
  s.first_k_ = static_cast<int>(k0);
  s.count_ = static_cast<int>(k1 - k0 + 1);
  return s;
}

OutputSchedule OutputSchedule::from_list(const std::string& path, double time_begin,
                                         double time_max) {
  std::ifstream in(path);
  if (!in) throw InputError("OutputListFilename '" + path + "' cannot be opened");
  OutputSchedule s;
  s.from_list_ = true;
  s.begin_ = time_begin;
  s.max_ = time_max;
  std::string line;
  int lineno = 0, prev_line = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::size_t c = line.find_first_of("%#");
    if (c != std::string::npos) line.erase(c);
    std::istringstream tokens(line);
    std::string a, b, extra;
    if (!(tokens >> a)) continue;
    tokens >> b >> extra;
    const std::string at = path + ":" + std::to_string(lineno) + ": ";
    double t = 0;
    if (!parse_double(a, t)) throw InputError(at + "cannot read '" + a + "' as an output time");
    int flag = 1;
    if (!b.empty() && !parse_int(b, flag))
      throw InputError(at + "cannot read '" + b + "' as an integer output flag");
    if (!extra.empty())
      throw InputError(at + "unexpected '" + extra + "'; expected a time and an optional flag");
    if (t < time_begin || t > time_max)
      throw InputError(at + "output time " + fmt(t) + " outside [TimeBegin, TimeMax] = [" +
                       fmt(time_begin) + ", " + fmt(time_max) + "]");
    if (!s.times_.empty() && !(t > s.times_.back()))
      throw InputError(at + "output time " + fmt(t) + " is not greater than " +
                       fmt(s.times_.back()) + " on line " + std::to_string(prev_line) +
                       "; times must increase");
    s.times_.push_back(t);
    s.flags_.push_back(flag);
    prev_line = lineno;
  }
  s.count_ = static_cast<int>(s.times_.size());
  return s;
}

double OutputSchedule::time_of(int k) const {
  if (from_list_) return times_.at(static_cast<std::size_t>(k));
  return raw_time(first_k_ + k);
}

int OutputSchedule::count() const {
  return count_;
}

std::optional<int> OutputSchedule::next_index_after(double t) const {
  // Times increase with k, so bisect for the first one beyond t.
  int lo = 0, hi = count_;
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    if (time_of(mid) > t)
      hi = mid;
    else
      lo = mid + 1;
  }
  if (lo >= count_) return std::nullopt;
  return lo;
}

std::optional<int> OutputSchedule::first_index_at_or_after(double t) const {
  int lo = 0, hi = count_;
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    if (time_of(mid) >= t)
      hi = mid;
    else
      lo = mid + 1;
  }
  if (lo >= count_) return std::nullopt;
  return lo;
}

std::optional<double> OutputSchedule::next_after(double t) const {
  if (auto k = next_index_after(t)) return time_of(*k);
  return std::nullopt;
}

int OutputSchedule::flag_of(int k) const {
  if (from_list_) return flags_.at(static_cast<std::size_t>(k));
  return 1;
}

}  // namespace gadfly::io
