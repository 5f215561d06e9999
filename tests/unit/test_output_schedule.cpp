// OutputSchedule: exact output times, next-output queries, output list parsing and its errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "expect_contains.hpp"
#include "gadfly/base/error.hpp"
#include "gadfly/io/output_schedule.hpp"
#include "gadfly/mpi/communicator.hpp"

using gadfly::InputError;
using gadfly::io::OutputSchedule;

// Substring check with the whole message on failure (GoogleMock is not available).
namespace {

// Each rank writes its own list file, so ranks never share a path.
std::string write_list(const std::string& tag, const std::string& text) {
  gadfly::mpi::Communicator comm;
  std::string path = "/tmp/gadfly_outlist_" + std::to_string(getpid()) + "_" +
                     std::to_string(comm.rank()) + "_" + tag + ".txt";
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::string& path, double begin, double max) {
  try {
    OutputSchedule::from_list(path, begin, max);
  } catch (const InputError& e) {
    std::remove(path.c_str());
    return e.what();
  }
  std::remove(path.c_str());
  return "no error";
}

}  // namespace

TEST(OutputSchedule, RegularTimesAreMultipliedNotAccumulated) {
  const double first = 0.0, dt = 0.1;
  auto s = OutputSchedule::regular(first, dt, 0.0, 100.0);
  EXPECT_EQ(s.count(), 1001);  // 0, 0.1, ..., 100 (TimeMax itself is an output)
  double accumulated = first;
  bool drifted = false;
  for (int k = 0; k < s.count(); ++k) {
    EXPECT_EQ(s.time_of(k), first + k * dt) << k;
    if (accumulated != first + k * dt) drifted = true;
    accumulated += dt;
  }
  EXPECT_TRUE(drifted) << "the test should exercise a case where summation drifts";
  EXPECT_EQ(s.time_of(1000), 100.0);
}

TEST(OutputSchedule, NextAfterIsStrictlyLater) {
  auto s = OutputSchedule::regular(0.5, 0.25, 0.5, 2.0);
  ASSERT_EQ(s.count(), 7);
  EXPECT_EQ(s.first_index_at_or_after(0.5).value(), 0);
  EXPECT_EQ(s.next_after(0.5).value(), 0.75);
  EXPECT_EQ(s.next_index_after(0.5).value(), 1);
  EXPECT_EQ(s.next_after(0.6).value(), 0.75);
  EXPECT_EQ(s.next_after(1.99).value(), 2.0);
  EXPECT_FALSE(s.next_after(2.0).has_value());
  EXPECT_EQ(s.next_after(-10.0).value(), 0.5);
}

TEST(OutputSchedule, FirstOutputBeforeTimeBeginIsSkippedAndNumberingStartsAtZero) {
  auto s = OutputSchedule::regular(0.0, 0.3, 1.0, 2.0);
  ASSERT_EQ(s.count(), 3);  // 1.2, 1.5, 1.8
  EXPECT_EQ(s.time_of(0), 0.0 + 4 * 0.3);
  EXPECT_EQ(s.time_of(2), 0.0 + 6 * 0.3);
}

TEST(OutputSchedule, MultiplicativeInComovingRuns) {
  auto s = OutputSchedule::regular(0.1, 2.0, 0.1, 1.0, true);
  ASSERT_EQ(s.count(), 4);  // 0.1, 0.2, 0.4, 0.8
  EXPECT_DOUBLE_EQ(s.time_of(3), 0.8);
  EXPECT_DOUBLE_EQ(s.next_after(0.4).value(), 0.8);
  EXPECT_THROW(OutputSchedule::regular(0.1, 1.0, 0.1, 1.0, true), InputError);
}

TEST(OutputSchedule, BadRegularParameters) {
  EXPECT_THROW(OutputSchedule::regular(0, 0, 0, 1), InputError);
  EXPECT_THROW(OutputSchedule::regular(0, -1, 0, 1), InputError);
  EXPECT_THROW(OutputSchedule::regular(0, 0.1, 1, 0), InputError);
  EXPECT_THROW(OutputSchedule::regular(0, 1e-12, 0, 1), InputError);  // too many outputs
}

TEST(OutputSchedule, ListWithCommentsAndFlags) {
  std::string path =
      write_list("good", "% output list\n0.1\n\n  0.25 1  # comment\n0.5 0\n#x\n1.0\n");
  auto s = OutputSchedule::from_list(path, 0.0, 1.0);
  std::remove(path.c_str());
  ASSERT_EQ(s.count(), 4);
  EXPECT_EQ(s.time_of(1), 0.25);
  EXPECT_EQ(s.flag_of(2), 0);
  EXPECT_EQ(s.flag_of(0), 1);
  EXPECT_EQ(s.next_after(0.25).value(), 0.5);
  EXPECT_FALSE(s.next_after(1.0).has_value());
}

TEST(OutputSchedule, ListErrorsNameFileAndLine) {
  std::string p = write_list("parse", "0.1\nabc\n");
  EXPECT_CONTAINS(error_of(p, 0, 1), p + ":2: cannot read 'abc'");
  p = write_list("order", "0.1\n0.3\n0.3\n");
  EXPECT_CONTAINS(error_of(p, 0, 1), p + ":3: output time 0.29999999999999999 is not greater");
  p = write_list("order2", "0.5\n% c\n0.2\n");
  {
    std::string e = error_of(p, 0, 1);
    EXPECT_CONTAINS(e, p + ":3:");
    EXPECT_CONTAINS(e, "line 1");
  }
  p = write_list("range", "0.1\n1.5\n");
  {
    std::string e = error_of(p, 0, 1);
    EXPECT_CONTAINS(e, p + ":2:");
    EXPECT_CONTAINS(e, "outside [TimeBegin");
  }
  p = write_list("below", "-0.5\n");
  EXPECT_CONTAINS(error_of(p, 0, 1), p + ":1:");
  p = write_list("flag", "0.1 x\n");
  EXPECT_CONTAINS(error_of(p, 0, 1), p + ":1: cannot read 'x' as an integer");
  p = write_list("extra", "0.1 1 2\n");
  EXPECT_CONTAINS(error_of(p, 0, 1), p + ":1: unexpected '2'");
  EXPECT_CONTAINS(error_of("/nonexistent/list.txt", 0, 1), "/nonexistent/list.txt");
}
