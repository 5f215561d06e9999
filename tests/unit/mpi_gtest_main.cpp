// GoogleTest main for gadfly: initialises MPI, runs every test on every rank, prints only on
// rank 0, and fails on all ranks if any rank failed (so ctest sees a failure on 2 or 3 ranks).
#include <gtest/gtest.h>

#include "gadfly/base/threads.hpp"
#include "gadfly/log/logger.hpp"
#include "gadfly/mpi/communicator.hpp"

int main(int argc, char** argv) {
  gadfly::mpi::Environment env(&argc, &argv);
  gadfly::threads::configure_from_environment();  // as gadfly: 1 thread unless OMP_NUM_THREADS
  gadfly::mpi::Communicator comm;
  gadfly::log::set_rank(comm.rank(), comm.size());
  gadfly::log::set_quiet(true);
  ::testing::InitGoogleTest(&argc, argv);
  if (comm.rank() != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  int local = RUN_ALL_TESTS();
  int failed = comm.max(local != 0 ? 1 : 0);
  if (comm.rank() == 0 && failed && local == 0)
    std::printf("a test failed on another rank (run that rank alone to see it)\n");
  return failed;
}
