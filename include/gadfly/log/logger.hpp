/// @file logger.hpp  The logger: the one global of gadfly. Knows the rank, prints on rank 0.
#pragma once

#include <cstdio>
#include <string>

namespace gadfly::log {

/// Set once after MPI_Init: this process's rank and the number of ranks.
void set_rank(int rank, int size);
/// This process's rank as known to the logger (0 before set_rank).
int rank();
/// Number of ranks as known to the logger.
int size();
/// Print a line on rank 0 only (a newline is appended).
void info(const std::string& line);
/// Print a line from any rank, prefixed with the rank (for diagnostics of one rank).
void rank_info(const std::string& line);
/// Print a warning on rank 0.
void warning(const std::string& line);
/// A number in %g form with the given significant digits (log lines that tests parse use 17).
std::string format_g(double x, int digits = 6);
/// Silence rank-0 output (unit tests).
void set_quiet(bool quiet);

}  // namespace gadfly::log
