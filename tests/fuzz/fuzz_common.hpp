/// @file fuzz_common.hpp  What the libFuzzer targets share: MPI started once (one rank), and
/// the fuzzer's bytes written to a file of this process for the readers that take a path.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "gadfly/log/logger.hpp"
#include "gadfly/mpi/communicator.hpp"

namespace gadfly::fuzz {

/// The communicator of the fuzz process (MPI initialised on first use, one rank).
inline const mpi::Communicator& comm() {
  static int argc = 0;
  static char** argv = nullptr;
  static mpi::Environment env(&argc, &argv);
  static mpi::Communicator c;
  static const bool quiet = [] {
    log::set_quiet(true);  // the readers' log lines would flood the fuzzer's output
    return true;
  }();
  (void)quiet;
  return c;
}

/// A file name of this process in /tmp: /tmp/gadfly_fuzz_<name>_<pid>.
inline std::string input_path(const std::string& name) {
  return "/tmp/gadfly_fuzz_" + name + "_" + std::to_string(::getpid());
}

/// Write the input to path.
inline void write_input(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "wb"), std::fclose);
  if (f && size) std::fwrite(data, 1, size, f.get());
}

}  // namespace gadfly::fuzz
