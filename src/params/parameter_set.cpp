// ParameterSet accessors, value and range texts, used-values output and the restart comparison.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "gadfly/base/error.hpp"
#include "internal.hpp"

namespace gadfly::params {

// --- ParameterSetBuilder -----------------------------------------------------------------

ParameterSetBuilder::ParameterSetBuilder(const std::string& source_file) {
  set_.entries_.resize(schema().size());
  set_.source_file_ = source_file;
}

void ParameterSetBuilder::set(std::size_t index, Value value, int line) {
  set_.entries_.at(index).value = std::move(value);
  set_.entries_.at(index).line = line;
}

void ParameterSetBuilder::mark_given(std::size_t index, int line) {
  set_.entries_.at(index).value = std::monostate{};
  set_.entries_.at(index).line = line;
}

const Value& ParameterSetBuilder::value(std::size_t index) const {
  return set_.entries_.at(index).value;
}

int ParameterSetBuilder::line(std::size_t index) const {
  return set_.entries_.at(index).line;
}

// --- Schema helpers ----------------------------------------------------------------------

const KeySpec* find_key(std::string_view name) {
  const std::size_t i = detail::index_of(name);
  return i < schema().size() ? &schema()[i] : nullptr;
}

std::string_view section_name(Section section) {
  switch (section) {
    case Section::Files:
      return "Files";
    case Section::Output:
      return "Output";
    case Section::Time:
      return "Time";
    case Section::Units:
      return "Units";
    case Section::Hydro:
      return "Hydro";
    case Section::Gravity:
      return "Gravity";
    case Section::Cosmology:
      return "Cosmology";
    case Section::Domain:
      return "Domain";
    case Section::RunControl:
      return "RunControl";
    case Section::Tree:
      return "Tree";
  }
  return "?";
}

namespace detail {

std::string format_double(double x) {
  char buf[40];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  // "3.085678e+21" -> "3.085678e21", "1e-05" -> "1e-5": the form people write by hand.
  std::string s(buf);
  const std::size_t e = s.find('e');
  if (e != std::string::npos) {
    std::string mantissa = s.substr(0, e);
    std::string exponent = s.substr(e + 1);
    std::string sign;
    if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
      if (exponent[0] == '-') sign = "-";
      exponent.erase(0, 1);
    }
    while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
    s = mantissa + "e" + sign + exponent;
  }
  // An integer is clearer written out when that is not longer: "120", not "1.2e2" (but "1e9").
  if (std::fabs(x) < 1e17 && x == std::floor(x)) {
    std::snprintf(buf, sizeof buf, "%.0f", x);
    if (std::strlen(buf) <= s.size()) s = buf;
  }
  return s;
}

std::string count_text(const KeySpec& spec) {
  std::string out;
  for (std::size_t i = 0; i < spec.allowed_counts.size(); ++i) {
    if (i > 0) out += (i + 1 == spec.allowed_counts.size()) ? " or " : ", ";
    out += std::to_string(spec.allowed_counts[i]);
  }
  return out.empty() ? "any number of" : out;
}

}  // namespace detail

std::string type_phrase(const KeySpec& spec) {
  switch (spec.type) {
    case ValueType::Int:
      return "an integer";
    case ValueType::Bool:
      return "a flag 0 or 1";
    case ValueType::Double:
      return "a floating-point number";
    case ValueType::String:
      return "a string";
    case ValueType::DoubleList:
      return "a list of " + detail::count_text(spec) + " floating-point numbers";
  }
  return "a value";
}

std::string range_text(const KeySpec& spec) {
  if (spec.type == ValueType::Bool) return "0 or 1";
  if (!spec.allowed.empty()) {
    if (spec.allowed.size() == 1) return std::to_string(spec.allowed.front());
    std::string out = "one of ";
    for (std::size_t i = 0; i < spec.allowed.size(); ++i)
      out += (i > 0 ? ", " : "") + std::to_string(spec.allowed[i]);
    return out;
  }
  const char* subject = spec.type == ValueType::DoubleList ? "each value" : "value";
  const auto lo = [&] {
    return detail::format_double(spec.min.value) + (spec.min.inclusive ? " <= " : " < ");
  };
  const auto hi = [&] {
    return std::string(spec.max.inclusive ? " <= " : " < ") + detail::format_double(spec.max.value);
  };
  if (spec.min.active && spec.max.active) return lo() + subject + hi();
  if (spec.min.active)
    return std::string(subject) + (spec.min.inclusive ? " >= " : " > ") +
           detail::format_double(spec.min.value);
  if (spec.max.active) return subject + hi();
  return "";
}

std::string value_text(const Value& value) {
  struct Visitor {
    std::string operator()(std::monostate) const { return ""; }
    std::string operator()(long long x) const { return std::to_string(x); }
    std::string operator()(double x) const { return detail::format_double(x); }
    std::string operator()(const std::string& s) const { return s; }
    std::string operator()(const std::vector<double>& xs) const {
      std::string out;
      for (std::size_t i = 0; i < xs.size(); ++i)
        out += (i > 0 ? " " : "") + detail::format_double(xs[i]);
      return out;
    }
  };
  return std::visit(Visitor{}, value);
}

// --- ParameterSet ------------------------------------------------------------------------

namespace {

const char* type_name(ValueType t) {
  switch (t) {
    case ValueType::Int:
      return "Int";
    case ValueType::Bool:
      return "Bool";
    case ValueType::Double:
      return "Double";
    case ValueType::String:
      return "String";
    case ValueType::DoubleList:
      return "DoubleList";
  }
  return "?";
}

}  // namespace

const ParameterSet::Entry& ParameterSet::entry(std::string_view key, ValueType expected,
                                               bool allow_bool_for_int) const {
  // These are programming errors (a module asking for a key the schema lacks, or with the wrong
  // getter), so they throw logic_error rather than InputError.
  const std::size_t i = detail::index_of(key);
  if (i == schema().size())
    throw std::logic_error("params: unknown key '" + std::string(key) +
                           "' (add it to src/params/schema.cpp)");
  if (entries_.size() != schema().size())
    throw std::logic_error("params: reading '" + std::string(key) +
                           "' from an empty ParameterSet (use parse_file or parse_text)");
  const ValueType t = schema()[i].type;
  if (t != expected && !(allow_bool_for_int && t == ValueType::Bool))
    throw std::logic_error("params: key '" + std::string(key) + "' has type " + type_name(t) +
                           ", read as " + type_name(expected));
  return entries_[i];
}

long long ParameterSet::get_int(std::string_view key) const {
  const Entry& e = entry(key, ValueType::Int, true);
  if (!std::holds_alternative<long long>(e.value))
    throw std::logic_error("params: key '" + std::string(key) + "' has no value");
  return std::get<long long>(e.value);
}

bool ParameterSet::get_bool(std::string_view key) const {
  const Entry& e = entry(key, ValueType::Bool, false);
  if (!std::holds_alternative<long long>(e.value))
    throw std::logic_error("params: key '" + std::string(key) + "' has no value");
  return std::get<long long>(e.value) != 0;
}

double ParameterSet::get_double(std::string_view key) const {
  const Entry& e = entry(key, ValueType::Double, false);
  if (!std::holds_alternative<double>(e.value))
    throw std::logic_error("params: key '" + std::string(key) +
                           "' has no value (optional key: check has_value first)");
  return std::get<double>(e.value);
}

const std::string& ParameterSet::get_string(std::string_view key) const {
  const Entry& e = entry(key, ValueType::String, false);
  if (!std::holds_alternative<std::string>(e.value))
    throw std::logic_error("params: key '" + std::string(key) + "' has no value");
  return std::get<std::string>(e.value);
}

std::vector<double> ParameterSet::get_doubles(std::string_view key) const {
  const Entry& e = entry(key, ValueType::DoubleList, false);
  if (!std::holds_alternative<std::vector<double>>(e.value)) return {};
  return std::get<std::vector<double>>(e.value);
}

bool ParameterSet::is_set(std::string_view key) const {
  const std::size_t i = detail::index_of(key);
  if (i == schema().size())
    throw std::logic_error("params: unknown key '" + std::string(key) + "'");
  return i < entries_.size() && entries_[i].line > 0;
}

bool ParameterSet::has_value(std::string_view key) const {
  const std::size_t i = detail::index_of(key);
  if (i == schema().size())
    throw std::logic_error("params: unknown key '" + std::string(key) + "'");
  return i < entries_.size() && !std::holds_alternative<std::monostate>(entries_[i].value);
}

int ParameterSet::line_of(std::string_view key) const {
  const std::size_t i = detail::index_of(key);
  if (i == schema().size())
    throw std::logic_error("params: unknown key '" + std::string(key) + "'");
  return i < entries_.size() ? entries_[i].line : 0;
}

std::vector<UsedValue> ParameterSet::used_values() const {
  std::vector<UsedValue> out;
  out.reserve(schema().size());
  for (std::size_t i = 0; i < schema().size(); ++i) {
    const KeySpec& spec = schema()[i];
    UsedValue u;
    u.name = std::string(spec.name);
    u.type = spec.type;
    u.section = spec.section;
    const Value& v = i < entries_.size() ? entries_[i].value : Value{};
    u.has_value = !std::holds_alternative<std::monostate>(v);
    u.defaulted = !(i < entries_.size() && entries_[i].line > 0);
    u.text = value_text(v);
    if (auto p = std::get_if<long long>(&v)) u.int_value = *p;
    if (auto p = std::get_if<double>(&v)) u.double_value = *p;
    if (auto p = std::get_if<std::vector<double>>(&v)) u.doubles = *p;
    out.push_back(std::move(u));
  }
  return out;
}

// --- Used-values output ------------------------------------------------------------------

std::string format_used_values(const ParameterSet& params) {
  const std::vector<UsedValue> used = params.used_values();
  std::size_t key_width = 0, value_width = 16;
  for (const UsedValue& u : used) {
    key_width = std::max(key_width, u.name.size());
    value_width = std::max(value_width, std::min<std::size_t>(u.text.size(), 40));
  }
  const auto pad = [](std::string s, std::size_t w) {
    if (s.size() < w) s.append(w - s.size(), ' ');
    return s;
  };
  std::string out = "% Parameters used by gadfly, read from '" + params.source_file() +
                    "'. '% default' marks values not given there.\n";
  int section = -1;
  for (const UsedValue& u : used) {
    if (static_cast<int>(u.section) != section) {
      section = static_cast<int>(u.section);
      out += "\n% --- " + std::string(section_name(u.section)) + "\n";
    }
    // A key without a value (unset optional key, empty string) cannot be written as
    // "Key value"; a comment keeps the file readable back with the same meaning.
    if (u.text.empty()) {
      out += "% " + pad(u.name, key_width + 2) + (u.has_value ? "(empty)" : "(not set)") + "\n";
      continue;
    }
    std::string line = pad(u.name, key_width + 4);
    if (u.defaulted)
      line += pad(u.text, value_width + 2) + "% default";
    else
      line += u.text;
    out += line + "\n";
  }
  return out;
}

void write_used_values(const ParameterSet& params, const std::string& path) {
  // Temporary name + rename: a crash never leaves a half-written file under the final name.
  const std::string tmp = path + ".tmp";
  const std::string text = format_used_values(params);
  const auto fail = [&](const std::string& what, int err) {
    std::remove(tmp.c_str());
    throw InputError("cannot write used parameter values to '" + path + "': " + what +
                     std::strerror(err));
  };
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) fail("", errno);
  errno = 0;
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int write_err = errno != 0 ? errno : EIO;
  const bool closed = std::fclose(f) == 0;  // fclose flushes: a full disk shows up here
  const int close_err = errno;
  if (!written) fail("", write_err);
  if (!closed) fail("", close_err);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("rename failed: ", errno);
}

// --- Restart comparison ------------------------------------------------------------------

RestartCheck check_restart_changes(const ParameterSet& checkpointed, const ParameterSet& current) {
  RestartCheck out;
  const std::vector<UsedValue> old_values = checkpointed.used_values();
  const std::vector<UsedValue> new_values = current.used_values();
  for (std::size_t i = 0; i < schema().size(); ++i) {
    const KeySpec& spec = schema()[i];
    const UsedValue& a = old_values[i];
    const UsedValue& b = new_values[i];
    if (a.has_value == b.has_value && a.text == b.text) continue;
    const std::string shown_a = a.has_value ? "'" + a.text + "'" : "(not set)";
    const std::string shown_b = b.has_value ? "'" + b.text + "'" : "(not set)";
    const int line = current.line_of(spec.name);
    const std::string where =
        current.source_file() + (line > 0 ? ":" + std::to_string(line) : std::string());
    const std::string change =
        "RESTART: " + a.name + " modified from " + shown_a + " to " + shown_b;
    if (spec.name == "TimeMax") {
      // The integer timeline can be rescaled to a later end, never to an earlier one (GADGET-4).
      if (a.has_value && b.has_value && b.double_value > a.double_value)
        out.changes.push_back(change);
      else
        out.errors.push_back(where + ": key 'TimeMax' value " + shown_b +
                             " is smaller than the checkpointed " + shown_a +
                             ": expected TimeMax >= " + a.text + " on restart");
    } else if (spec.changeable_on_restart) {
      out.changes.push_back(change);
    } else {
      out.errors.push_back(where + ": key '" + a.name + "' may not change on restart: the " +
                           "checkpoint has " + shown_a + ", the parameter file " + shown_b +
                           "; restore the old value or restart from a snapshot (restart flag 2)");
    }
  }
  return out;
}

}  // namespace gadfly::params
