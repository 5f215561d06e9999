// libFuzzer target: the parameter-file parser. Any text ends in a parameter set or in a list
// of errors that name the file and line; nothing else (no crash, no other exception).
#include <cstdint>
#include <string>

#include "gadfly/params/parameters.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  gadfly::params::ParseResult r = gadfly::params::parse_text(text, "fuzz.param");
  if (r.ok()) {
    (void)gadfly::params::format_used_values(r.params);  // what the run writes of a good file
  } else if (gadfly::params::format_errors(r).find("fuzz.param") == std::string::npos) {
    __builtin_trap();  // every message names the file
  }
  return 0;
}
