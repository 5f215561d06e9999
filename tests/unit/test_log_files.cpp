// The GADGET-style log files: FlushCpuTimeDiff decides when lines reach the disk.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "gadfly/base/error.hpp"
#include "gadfly/log/log_files.hpp"
#include "gadfly/log/timers.hpp"
#include "gadfly/mpi/communicator.hpp"

namespace fs = std::filesystem;

namespace {

std::string read_all(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A scratch directory per process: the tests run on 1, 2 and 3 ranks at once.
fs::path scratch_dir(const std::string& name) {
  fs::path dir =
      fs::temp_directory_path() / ("gadfly_test_log_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

gadfly::log::StepInfo step(long long n) {
  gadfly::log::StepInfo s;
  s.step = n;
  s.time = 0.5 * n;
  return s;
}

}  // namespace

TEST(LogFiles, FlushCpuTimeDiffZeroWritesEveryLineAtOnce) {
  const fs::path dir = scratch_dir("every");
  gadfly::log::Timers timers({"a"});
  gadfly::log::LogFiles logs(dir.string(), true, timers, 0.0);
  logs.info(step(7));
  EXPECT_NE(read_all(dir / "info.txt").find("Sync-Point 7,"), std::string::npos);
  fs::remove_all(dir);
}

TEST(LogFiles, FlushCpuTimeDiffHoldsLinesUntilDueOrClosed) {
  const fs::path dir = scratch_dir("held");
  gadfly::log::Timers timers({"a"});
  {
    gadfly::log::LogFiles logs(dir.string(), true, timers, 1e9);
    logs.info(step(7));
    gadfly::log::EnergyTotals e;
    e.time = 1.0;
    e.kinetic[1] = 2.0;
    logs.energy(e);
    // Not due for 1e9 s: nothing of the line is on disk yet (the stream buffers it).
    EXPECT_EQ(read_all(dir / "info.txt").find("Sync-Point 7,"), std::string::npos);
  }
  // Closing the files flushes them.
  EXPECT_NE(read_all(dir / "info.txt").find("Sync-Point 7,"), std::string::npos);
  EXPECT_NE(read_all(dir / "energy.txt").find("# time"), std::string::npos);
  fs::remove_all(dir);
}

TEST(LogFiles, ResumeCutsBackToTheSavedLengthsAndAppends) {
  // A run resumed from restart files: lines written after the restart point (by a run killed
  // later) are cut away, the rest is kept, headers are not written again.
  const fs::path dir = scratch_dir("resume");
  gadfly::log::Timers timers({"a"});
  std::vector<std::int64_t> sizes;
  {
    gadfly::log::LogFiles logs(dir.string(), true, timers, 0.0);
    logs.info(step(1));
    sizes = logs.sizes();
    logs.info(step(2));  // after the restart point
  }
  ASSERT_EQ(sizes.size(), 5u);
  {
    gadfly::log::LogFiles logs(dir.string(), true, timers, 0.0, &sizes);
    logs.info(step(3));
  }
  const std::string text = read_all(dir / "info.txt");
  EXPECT_EQ(text.find("Sync-Point 2,"), std::string::npos);
  EXPECT_NE(text.find("Sync-Point 1,"), std::string::npos);
  EXPECT_NE(text.find("Sync-Point 3,"), std::string::npos);
  EXPECT_EQ(text.find("# Sync-Point"), text.rfind("# Sync-Point"));  // one header
  // A log shorter than the saved length (another folder's files) is refused by name.
  std::vector<std::int64_t> longer = sizes;
  longer[0] += 100000;
  EXPECT_THROW(gadfly::log::LogFiles(dir.string(), true, timers, 0.0, &longer), gadfly::InputError);
  fs::remove_all(dir);
}
