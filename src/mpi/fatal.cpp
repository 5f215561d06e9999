#include "gadfly/base/error.hpp"

#include <mpi.h>

#include <cstdlib>
#include <iostream>

#include "gadfly/log/logger.hpp"

namespace gadfly {

void fatal_error(const std::string& message, const char* function, const char* file, int line) {
  std::cerr << "Code termination on task=" << log::rank() << ", function " << function
            << "(), file " << file << ", line " << line << ": " << message << std::endl;
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (initialised) MPI_Abort(MPI_COMM_WORLD, 1);
  std::exit(1);
}

}  // namespace gadfly
