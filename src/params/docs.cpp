// schema_markdown(): the parameter reference, docs/parameters.md, generated from the schema so
// that the documentation cannot drift from the code (test_params_doc compares the two).
#include <string>

#include "internal.hpp"

namespace gadfly::params {
namespace {

const char* kIntro = R"(# Parameters

<!-- Generated from the schema in src/params/schema.cpp by gadfly::params::schema_markdown().
     Do not edit by hand. Regenerate with
       GADFLY_REGENERATE_DOCS=1 ./build/release/tests/test_params_doc
     (or, once the application has it, gadfly --print-parameter-doc > docs/parameters.md). -->

gadfly reads a parameter file in GADGET syntax; the key names are GADGET-4's wherever GADGET-4
has the key, so most GADGET parameter files need few changes.

## Syntax

- One `Key value` pair per line. Keys are case-sensitive; the order does not matter.
- An optional `=` may separate key and value: `Key value`, `Key = value` and `Key=value` are
  the same.
- `%` or `#` starts a comment, on a line of its own or after the value. Words after the value
  are ignored as well (GADGET reads only the first two words of a line).
- A list key (`BoxSize`) takes the numbers after it, separated by blanks or commas
  (`BoxSize 1 2 3` or `BoxSize 1,2,3`), up to the first word that is not a number.
- Strings are one word (no blanks). Integers are written without `.` or exponent; `inf` and
  `nan` are refused; a flag is `0` or `1`.
- Most keys have a default; the run prints, and writes to `OutputDir/parameters-usedvalues` and
  to every snapshot (`/Parameters`), the value of every key, marking the ones defaulted. That
  file can be read back as a parameter file.
- Every problem in the file (unknown key, with a "did you mean" suggestion; duplicate; missing
  required key; a value that is not a number, is out of range or not allowed) is reported at
  once with `file:line`, and the run stops before doing anything.

The *Restart* column says whether a key may change when a run resumes from restart files:
*may change* keys take the new value (the change is logged), *fixed* keys must keep the
checkpointed value (restart from a snapshot to change them), and `TimeMax` may grow but not
shrink.
)";

// Markdown table cells must not contain '|'.
std::string cell(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else
      out += c;
  }
  return out;
}

std::string code(const std::string& s) {
  return "`" + s + "`";
}

std::string type_cell(const KeySpec& spec) {
  switch (spec.type) {
    case ValueType::Int:
      return "integer";
    case ValueType::Bool:
      return "flag";
    case ValueType::Double:
      return "float";
    case ValueType::String:
      return "string";
    case ValueType::DoubleList:
      return detail::count_text(spec) + " floats";
  }
  return "";
}

std::string default_cell(const KeySpec& spec) {
  switch (spec.presence) {
    case Presence::Required:
      return "**required**";
    case Presence::Optional:
      return spec.default_from.empty() ? "unset" : "= " + code(std::string(spec.default_from));
    case Presence::Defaulted: {
      const std::string text = value_text(spec.default_value);
      return text.empty() ? "empty" : code(text);
    }
  }
  return "";
}

std::string restart_cell(const KeySpec& spec) {
  if (spec.name == "TimeMax") return "may grow";
  return spec.changeable_on_restart ? "may change" : "fixed";
}

}  // namespace

std::string schema_markdown() {
  std::string out = kIntro;
  int section = -1;
  for (const KeySpec& spec : schema()) {
    if (static_cast<int>(spec.section) != section) {
      section = static_cast<int>(spec.section);
      out += "\n## " + std::string(section_name(spec.section)) + "\n\n";
      out += "| Key | Type | Default | Valid values | Restart | Description |\n";
      out += "|---|---|---|---|---|---|\n";
    }
    const std::string range = range_text(spec);
    out += "| " + code(std::string(spec.name)) + " | " + type_cell(spec) + " | " +
           default_cell(spec) + " | " + (range.empty() ? "" : code(range)) + " | " +
           restart_cell(spec) + " | " + cell(std::string(spec.doc)) + " |\n";
  }
  out +=
      "\n## Not implemented yet\n\n"
      "These GADGET-4 keys are refused by name (the run stops with `key 'X': not implemented "
      "yet`), because a key that is accepted and then ignored makes a silently different run. "
      "Each returns with the module that makes it act.\n\n"
      "| Key | Why it is refused |\n|---|---|\n";
  for (const auto& [key, why] : detail::not_implemented_keys())
    out += "| " + code(std::string(key)) + " | " + cell(std::string(why)) + " |\n";
  return out;
}

}  // namespace gadfly::params
