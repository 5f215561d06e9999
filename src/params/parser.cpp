// GADGET-syntax parameter parser: reads every line, checks it against the schema and collects
// every problem (so a user fixes a file in one go, not one error per run).
//
// Syntax (formats.md 2.1): "Key value [ignored words]" per line; '%' or '#' starts a comment
// anywhere; an optional '=' may separate key and value; keys are case-sensitive; blank lines and
// CRLF line ends are fine. A DoubleList key takes the numbers that follow it (separated by blanks
// or commas) up to the first word that is not a number.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#include "internal.hpp"

namespace gadfly::params {
namespace {

constexpr int kMaxSuggestionDistance = 3;

std::string_view trim(std::string_view s) {
  const auto is_space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_words(std::string_view s) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    std::size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    if (j > i) words.push_back(s.substr(i, j - i));
    i = j;
  }
  return words;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Levenshtein distance (two-row dynamic programme); keys are short, cost does not matter.
int edit_distance(std::string_view a, std::string_view b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int subst = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, subst});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// Closest schema key: a case-insensitive match first, else the smallest edit distance <= 3.
std::string_view suggestion(std::string_view key) {
  const std::string key_lower = lower(key);
  for (const KeySpec& s : schema())
    if (lower(s.name) == key_lower) return s.name;
  std::string_view best;
  int best_distance = kMaxSuggestionDistance + 1;
  for (const KeySpec& s : schema()) {
    const int d = edit_distance(key, s.name);
    if (d < best_distance) {
      best_distance = d;
      best = s.name;
    }
  }
  return best;
}

bool is_non_finite_word(std::string_view w) {
  std::string s = lower(w);
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.erase(0, 1);
  return s == "inf" || s == "infinity" || s == "nan" || s.rfind("nan(", 0) == 0;
}

// Length of the longest prefix of w that is a decimal number [+-]digits[.digits][e[+-]digits];
// 0 if none. Hand-written so that hex floats and "inf" (which strtod accepts) are refused.
std::size_t scan_decimal(std::string_view w, bool* has_fraction_or_exponent) {
  std::size_t i = 0;
  *has_fraction_or_exponent = false;
  if (i < w.size() && (w[i] == '+' || w[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < w.size() && std::isdigit(static_cast<unsigned char>(w[i]))) ++i, ++digits;
  if (i < w.size() && w[i] == '.') {
    std::size_t j = i + 1, frac = 0;
    while (j < w.size() && std::isdigit(static_cast<unsigned char>(w[j]))) ++j, ++frac;
    if (digits + frac > 0) {
      i = j;
      digits += frac;
      *has_fraction_or_exponent = true;
    }
  }
  if (digits == 0) return 0;
  if (i < w.size() && (w[i] == 'e' || w[i] == 'E')) {
    std::size_t j = i + 1;
    if (j < w.size() && (w[j] == '+' || w[j] == '-')) ++j;
    std::size_t exp_digits = 0;
    while (j < w.size() && std::isdigit(static_cast<unsigned char>(w[j]))) ++j, ++exp_digits;
    if (exp_digits > 0) {
      i = j;
      *has_fraction_or_exponent = true;
    }
  }
  return i;
}

// Does a word start like a number (so that it belongs to a list rather than to the comment)?
bool looks_numeric(std::string_view w) {
  if (w.empty()) return false;
  if (is_non_finite_word(w)) return true;
  std::size_t i = (w[0] == '+' || w[0] == '-') ? 1 : 0;
  if (i < w.size() && w[i] == '.') ++i;
  return i < w.size() && std::isdigit(static_cast<unsigned char>(w[i]));
}

// Each parse_* returns "" on success, else "<problem>: expected <what>" (after "value 'w' ").
std::string parse_double(std::string_view w, double* out) {
  const char* expected = "expected a floating-point number";
  if (is_non_finite_word(w)) return std::string("is not finite: ") + expected;
  bool frac = false;
  const std::size_t n = scan_decimal(w, &frac);
  if (n == 0) return std::string("is not a number: ") + expected;
  if (n < w.size())
    return "has trailing characters '" + std::string(w.substr(n)) +
           "' after the number: " + expected;
  const std::string s(w);
  errno = 0;
  const double x = std::strtod(s.c_str(), nullptr);
  if (!std::isfinite(x))
    return std::string("is too large for a double: expected a finite floating-point number");
  if (errno == ERANGE && x == 0.0)
    return std::string("is too small for a double (it would become 0): ") + expected;
  *out = x;
  return "";
}

std::string parse_int(std::string_view w, long long* out) {
  const char* expected = "expected an integer";
  if (is_non_finite_word(w)) return std::string("is not finite: ") + expected;
  bool frac = false;
  const std::size_t n = scan_decimal(w, &frac);
  if (n == 0) return std::string("is not a number: ") + expected;
  if (n < w.size())
    return "has trailing characters '" + std::string(w.substr(n)) +
           "' after the number: " + expected;
  if (frac) return std::string("is not an integer: ") + expected + " (no '.' or exponent)";
  const std::string s(w);
  errno = 0;
  const long long x = std::strtoll(s.c_str(), nullptr, 10);
  if (errno == ERANGE) return std::string("is too large: expected a 64-bit integer");
  *out = x;
  return "";
}

bool in_bound(double x, const Bound& lo, const Bound& hi) {
  if (lo.active && (lo.inclusive ? x < lo.value : x <= lo.value)) return false;
  if (hi.active && (hi.inclusive ? x > hi.value : x >= hi.value)) return false;
  return true;
}

// Range, allowed set and count checks of a parsed value; "" if fine.
std::string check_valid(const KeySpec& spec, const Value& v) {
  const std::string expected = "expected " + range_text(spec);
  switch (spec.type) {
    case ValueType::Int:
    case ValueType::Bool: {
      const long long x = std::get<long long>(v);
      const bool bool_ok = spec.type != ValueType::Bool || x == 0 || x == 1;
      const bool set_ok =
          spec.allowed.empty() ||
          std::find(spec.allowed.begin(), spec.allowed.end(), x) != spec.allowed.end();
      if (!bool_ok || !set_ok) return "not allowed: " + expected;
      if (!in_bound(static_cast<double>(x), spec.min, spec.max)) return "out of range: " + expected;
      return "";
    }
    case ValueType::Double:
      if (!in_bound(std::get<double>(v), spec.min, spec.max)) return "out of range: " + expected;
      return "";
    case ValueType::DoubleList: {
      const auto& xs = std::get<std::vector<double>>(v);
      const int count = static_cast<int>(xs.size());
      if (!spec.allowed_counts.empty() &&
          std::find(spec.allowed_counts.begin(), spec.allowed_counts.end(), count) ==
              spec.allowed_counts.end())
        return "has " + std::to_string(count) + (count == 1 ? " value" : " values") +
               ": expected " + detail::count_text(spec) + " values";
      for (double x : xs)
        if (!in_bound(x, spec.min, spec.max)) return "out of range: " + expected;
      return "";
    }
    case ValueType::String:
      return "";
  }
  return "";
}

// Parse the words after a key into a value of the key's type; "" on success.
std::string parse_value(const KeySpec& spec, const std::vector<std::string_view>& words, Value* out,
                        std::string* shown) {
  *shown = std::string(words.front());
  switch (spec.type) {
    case ValueType::Int:
    case ValueType::Bool: {
      long long x = 0;
      std::string e = parse_int(words.front(), &x);
      if (!e.empty()) return e;
      *out = x;
      return "";
    }
    case ValueType::Double: {
      double x = 0;
      std::string e = parse_double(words.front(), &x);
      if (!e.empty()) return e;
      *out = x;
      return "";
    }
    case ValueType::String:
      *out = std::string(words.front());
      return "";
    case ValueType::DoubleList: {
      // Split on commas too, so "1,2,3" and "1, 2, 3" work like "1 2 3".
      std::vector<std::string_view> items;
      for (std::string_view w : words) {
        std::size_t start = 0;
        while (start <= w.size()) {
          const std::size_t comma = std::min(w.find(',', start), w.size());
          if (comma > start) items.push_back(w.substr(start, comma - start));
          start = comma + 1;
        }
      }
      std::vector<double> xs;
      shown->clear();
      for (std::size_t k = 0; k < items.size(); ++k) {
        if (k > 0 && !looks_numeric(items[k])) break;  // the rest is an ignored comment
        if (k > 0) *shown += ' ';
        *shown += std::string(items[k]);
        double x = 0;
        std::string e = parse_double(items[k], &x);
        if (!e.empty()) {
          *shown = std::string(items[k]);
          return e;
        }
        xs.push_back(x);
      }
      *out = std::move(xs);
      return "";
    }
  }
  return "";
}

// First byte that cannot be in a text file (NUL or another control character), or npos.
std::size_t find_binary_byte(const std::string& text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f' && c != '\v') || c == 0x7f)
      return i;
  }
  return std::string::npos;
}

std::string at(const std::string& file, int line) {
  return file + ":" + std::to_string(line);
}

}  // namespace

ParseResult parse_text(const std::string& text_in, const std::string& file) {
  ParseResult result;
  ParameterSetBuilder set(file);
  std::vector<std::string>& errors = result.errors;

  std::string_view text(text_in);
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte-order mark
  if (trim(text).empty()) {
    errors.push_back(file + ": the parameter file is empty: expected lines 'Key value'");
    result.params = set.release();
    return result;
  }
  const std::size_t bad = find_binary_byte(text_in);
  if (bad != std::string::npos) {
    const int line = 1 + static_cast<int>(std::count(text_in.begin(), text_in.begin() + bad, '\n'));
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02x", static_cast<unsigned char>(text_in[bad]));
    errors.push_back(at(file, line) + ": byte " + byte +
                     " is not text: this looks like a binary file, not a parameter file");
    result.params = set.release();
    return result;
  }

  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    line = line.substr(0, line.find_first_of("%#"));
    line = trim(line);
    if (line.empty()) continue;

    std::size_t k = 0;
    while (k < line.size() && line[k] != '=' && !std::isspace(static_cast<unsigned char>(line[k])))
      ++k;
    const std::string key(line.substr(0, k));
    if (key.empty()) {
      errors.push_back(at(file, line_no) + ": line starts with '=': expected 'Key value'");
      continue;
    }
    std::string_view rest = trim(line.substr(k));
    if (!rest.empty() && rest.front() == '=') rest = trim(rest.substr(1));

    const std::size_t idx = detail::index_of(key);
    if (idx == schema().size()) {
      if (const std::string_view why = detail::not_implemented_reason(key); !why.empty()) {
        errors.push_back(at(file, line_no) + ": key '" + key + "': not implemented yet (" +
                         std::string(why) + "); remove the line");
        continue;
      }
      std::string msg = at(file, line_no) + ": unknown key '" + key + "'";
      const std::string_view hint = detail::foreign_key_hint(key);
      const std::string_view near = suggestion(key);
      if (!hint.empty())
        msg += " (" + std::string(hint) + ")";
      else if (!near.empty())
        msg += " (did you mean '" + std::string(near) + "'?)";
      else
        msg += " (docs/parameters.md lists every key)";
      errors.push_back(msg);
      continue;
    }
    const KeySpec& spec = schema()[idx];
    if (set.line(idx) > 0) {
      errors.push_back(at(file, line_no) + ": duplicate key '" + key + "': first given on line " +
                       std::to_string(set.line(idx)) + ", again on line " +
                       std::to_string(line_no) + " (keep one)");
      continue;
    }
    const std::vector<std::string_view> words = split_words(rest);
    if (words.empty()) {
      errors.push_back(at(file, line_no) + ": key '" + key + "' has no value: expected " +
                       type_phrase(spec));
      set.mark_given(idx, line_no);
      continue;
    }
    Value value;
    std::string shown;
    std::string problem = parse_value(spec, words, &value, &shown);
    if (problem.empty() && spec.check != nullptr) {
      problem = spec.check(value);
      if (!problem.empty()) problem = "refused: " + problem;
    }
    if (problem.empty()) problem = check_valid(spec, value);
    if (!problem.empty()) {
      errors.push_back(at(file, line_no) + ": key '" + key + "' value '" + shown + "' " + problem);
      set.mark_given(idx, line_no);
      continue;
    }
    set.set(idx, std::move(value), line_no);
  }

  // Defaults, then defaults taken from other keys (two passes resolve a chain of two).
  for (std::size_t i = 0; i < schema().size(); ++i) {
    const KeySpec& spec = schema()[i];
    if (set.line(i) > 0) continue;
    if (spec.presence == Presence::Required)
      errors.push_back(file + ": missing required key '" + std::string(spec.name) + "' (" +
                       type_phrase(spec) + ": " + std::string(spec.doc) + ")");
    else if (spec.presence == Presence::Defaulted)
      set.set(i, spec.default_value, 0);
  }
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < schema().size(); ++i) {
      const KeySpec& spec = schema()[i];
      if (spec.default_from.empty() || set.line(i) > 0) continue;
      const Value& source = set.value(detail::index_of(spec.default_from));
      if (!std::holds_alternative<std::monostate>(source)) set.set(i, source, 0);
    }
  }

  detail::cross_check(set, file, errors);
  result.params = set.release();
  return result;
}

ParseResult parse_file(const std::string& path) {
  ParseResult result;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    result.errors.push_back("cannot read parameter file '" + path +
                            "': it is a directory, not a file");
    result.params = ParameterSetBuilder(path).release();
    return result;
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    result.errors.push_back("cannot open parameter file '" + path + "': " + std::strerror(errno));
    result.params = ParameterSetBuilder(path).release();
    return result;
  }
  std::string text;
  char buffer[1 << 14];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) text.append(buffer, n);
  const bool failed = std::ferror(f) != 0;
  const int err = errno;
  std::fclose(f);
  if (failed) {
    result.errors.push_back("cannot read parameter file '" + path + "': " + std::strerror(err));
    result.params = ParameterSetBuilder(path).release();
    return result;
  }
  return parse_text(text, path);
}

std::string format_errors(const ParseResult& result) {
  if (result.ok()) return "";
  const std::size_t n = result.errors.size();
  std::string out = std::to_string(n) + (n == 1 ? " problem" : " problems") + " in file " +
                    result.params.source_file() + ":\n";
  for (const std::string& e : result.errors) out += e + "\n";
  return out;
}

}  // namespace gadfly::params
