/// @file error.hpp  Error type used for bad input (parameters, ICs, command line).
///
/// Modules throw gadfly::InputError for malformed user input; the application collects errors
/// from all ranks (mpi::Communicator::agree_on_error) so that one message is printed and every
/// rank exits non-zero. Internal failures in the middle of a run use GADFLY_FATAL, which prints
/// rank, function, file and line and aborts all ranks.
#pragma once

#include <stdexcept>
#include <string>

namespace gadfly {

/// Malformed user input: the message names the file, key or line, what was found and expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A failure during the run that every rank detects together (after a collective step), e.g.
/// smoothing lengths that do not converge; main prints it once and all ranks exit non-zero.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Print "Code termination on task=N, function f(), file F, line L: message" and abort all ranks.
[[noreturn]] void fatal_error(const std::string& message, const char* function, const char* file,
                              int line);

}  // namespace gadfly

/// Abort every rank with a message naming rank, function, file and line (GADGET-4 style).
#define GADFLY_FATAL(msg) ::gadfly::fatal_error((msg), __func__, __FILE__, __LINE__)
