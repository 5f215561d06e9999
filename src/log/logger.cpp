#include "gadfly/log/logger.hpp"

#include <iostream>

namespace gadfly::log {
namespace {
// The logger is the only global state of gadfly (DESIGN.md section 13).
struct LoggerState {
  int rank = 0;
  int size = 1;
  bool quiet = false;
};
LoggerState& state() {
  static LoggerState s;
  return s;
}
}  // namespace

void set_rank(int rank, int size) {
  state().rank = rank;
  state().size = size;
}
int rank() {
  return state().rank;
}
int size() {
  return state().size;
}
void set_quiet(bool quiet) {
  state().quiet = quiet;
}

std::string format_g(double x, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

void info(const std::string& line) {
  if (state().rank == 0 && !state().quiet) std::cout << line << '\n' << std::flush;
}
void rank_info(const std::string& line) {
  std::cout << "[rank " << state().rank << "] " << line << '\n' << std::flush;
}
void warning(const std::string& line) {
  if (state().rank == 0 && !state().quiet) std::cout << "WARNING: " << line << '\n' << std::flush;
}

}  // namespace gadfly::log
