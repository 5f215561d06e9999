// Used values (parameters-usedvalues, /Parameters) and the restart comparison.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "gadfly/base/error.hpp"
#include "gadfly/params/parameters.hpp"

namespace fs = std::filesystem;
namespace gp = gadfly::params;

namespace {

const std::string kMinimal =
    "InitCondFile ics.hdf5\n"
    "TimeBegin 0\n"
    "TimeMax 1\n"
    "TimeBetSnapshot 0.1\n";

gp::ParameterSet parse_ok(const std::string& text, const std::string& name = "run.param") {
  gp::ParseResult r = gp::parse_text(text, name);
  EXPECT_TRUE(r.ok()) << gp::format_errors(r);
  return r.params;
}

fs::path scratch_dir() {
  fs::path dir =
      fs::temp_directory_path() / ("gadfly_test_params_out_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Same value for every key (text form is exact: doubles are written in round-trip form).
void expect_same_values(const gp::ParameterSet& a, const gp::ParameterSet& b) {
  const auto ua = a.used_values();
  const auto ub = b.used_values();
  ASSERT_EQ(ua.size(), ub.size());
  for (std::size_t i = 0; i < ua.size(); ++i) {
    EXPECT_EQ(ua[i].name, ub[i].name);
    EXPECT_EQ(ua[i].has_value, ub[i].has_value) << ua[i].name;
    EXPECT_EQ(ua[i].text, ub[i].text) << ua[i].name;
    EXPECT_EQ(ua[i].int_value, ub[i].int_value) << ua[i].name;
    EXPECT_EQ(ua[i].double_value, ub[i].double_value) << ua[i].name;  // bitwise, not approx
    EXPECT_EQ(ua[i].doubles, ub[i].doubles) << ua[i].name;
  }
}

}  // namespace

TEST(ParamsUsedValues, EverySchemaKeyWithNumbers) {
  const gp::ParameterSet p = parse_ok(kMinimal + "BoxSize 1 2 3\nCourantFac 0.2\n");
  const auto used = p.used_values();
  ASSERT_EQ(used.size(), gp::schema().size());
  for (std::size_t i = 0; i < used.size(); ++i) EXPECT_EQ(used[i].name, gp::schema()[i].name);
  const auto find = [&](const std::string& name) {
    for (const auto& u : used)
      if (u.name == name) return u;
    ADD_FAILURE() << name;
    return gp::UsedValue{};
  };
  const auto courant = find("CourantFac");
  EXPECT_EQ(courant.type, gp::ValueType::Double);
  EXPECT_DOUBLE_EQ(courant.double_value, 0.2);
  EXPECT_EQ(courant.text, "0.2");
  EXPECT_FALSE(courant.defaulted);
  EXPECT_EQ(courant.section, gp::Section::Time);
  const auto files = find("NumFilesPerSnapshot");
  EXPECT_EQ(files.int_value, 1);
  EXPECT_TRUE(files.defaulted);
  const auto box = find("BoxSize");
  EXPECT_EQ(box.doubles, std::vector<double>({1, 2, 3}));
  EXPECT_EQ(box.text, "1 2 3");
  const auto ic = find("InitCondFile");
  EXPECT_EQ(ic.text, "ics.hdf5");
  EXPECT_EQ(find("UnitLength_in_cm").text, "3.085678e21");
  EXPECT_EQ(find("GammaAdiabatic").text, "1.6666666666666667");
  EXPECT_EQ(find("TimeLimitCPU").text, "1e9");
  EXPECT_TRUE(find("TimeOfFirstSnapshot").defaulted);  // taken from TimeBegin
}

TEST(ParamsUsedValues, FormatIsAlignedAndMarksDefaults) {
  const gp::ParameterSet p = parse_ok(kMinimal + "CourantFac 0.2\n");
  const std::string out = gp::format_used_values(p);
  std::istringstream in(out);
  std::string line;
  std::size_t value_column = 0;
  int key_lines = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    ++key_lines;
    const std::size_t key_end = line.find(' ');
    const std::size_t col = line.find_first_not_of(' ', key_end);
    if (value_column == 0) value_column = col;
    EXPECT_EQ(col, value_column) << line;
    const std::string key = line.substr(0, key_end);
    EXPECT_EQ(line.find("% default") != std::string::npos, !p.is_set(key)) << line;
  }
  // All keys but the unset BoxSize, ExternalAcceleration, ExternalPotentialCentre and the empty
  // OutputListFilename are "Key value" lines.
  EXPECT_EQ(key_lines, static_cast<int>(gp::schema().size()) - 4);
  EXPECT_NE(out.find("\nCourantFac "), std::string::npos);
  EXPECT_NE(out.find("% BoxSize "), std::string::npos);
  EXPECT_NE(out.find("(not set)"), std::string::npos);
  EXPECT_NE(out.find("% OutputListFilename "), std::string::npos);
  EXPECT_NE(out.find("% --- Hydro\n"), std::string::npos);
}

TEST(ParamsUsedValues, RoundTripGivesTheSameValues) {
  const std::string text = kMinimal +
                           "BoxSize 1.5 2.25 0.1\n"
                           "CourantFac 0.3\n"
                           "MaxSizeTimestep 0.0033333333333333335\n"
                           "UnitLength_in_cm 3.0856775814913673e24\n"
                           "MinEgySpec 1e-300\n"
                           "OutputDir /scratch/run_1\n"
                           "NumFilesPerSnapshot 8\n"
                           "OutputListFilename times.txt\n"
                           "EnergyEntropySwitch 1\n";
  const gp::ParameterSet p = parse_ok(text);
  const std::string once = gp::format_used_values(p);
  const gp::ParameterSet q = parse_ok(once, "parameters-usedvalues");
  expect_same_values(p, q);
  // From the second generation on (every key given) the file is a fixed point.
  const std::string twice = gp::format_used_values(q);
  const std::string thrice = gp::format_used_values(parse_ok(twice, "parameters-usedvalues"));
  EXPECT_EQ(twice, thrice);
  EXPECT_EQ(twice.find("% default\n"), std::string::npos);

  // Defaults only (empty strings and unset keys come back the same way too).
  const gp::ParameterSet d = parse_ok(kMinimal);
  expect_same_values(d, parse_ok(gp::format_used_values(d)));
}

TEST(ParamsUsedValues, WriteIsAtomicAndReportsFailures) {
  const fs::path dir = scratch_dir();
  const fs::path file = dir / "parameters-usedvalues";
  const gp::ParameterSet p = parse_ok(kMinimal);
  gp::write_used_values(p, file.string());
  EXPECT_EQ(read(file), gp::format_used_values(p));
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  gp::write_used_values(p, file.string());  // overwrites
  EXPECT_EQ(read(file), gp::format_used_values(p));

  const std::string bad = (dir / "no_such_dir" / "parameters-usedvalues").string();
  try {
    gp::write_used_values(p, bad);
    ADD_FAILURE() << "expected InputError";
  } catch (const gadfly::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot write used parameter values to '" + bad + "': No such file or directory");
  }
  fs::remove_all(dir);
}

TEST(ParamsRestart, ChangeableKeysAcceptedFixedKeysRefused) {
  const gp::ParameterSet old_p = parse_ok(kMinimal + "BoxSize 10\n");
  EXPECT_TRUE(gp::check_restart_changes(old_p, old_p).ok());
  EXPECT_TRUE(gp::check_restart_changes(old_p, old_p).changes.empty());

  const gp::ParameterSet changed =
      parse_ok(kMinimal + "BoxSize 10\nCourantFac 0.1\nTimeLimitCPU 3600\n", "new.param");
  gp::RestartCheck c = gp::check_restart_changes(old_p, changed);
  EXPECT_TRUE(c.ok());
  ASSERT_EQ(c.changes.size(), 2u);
  EXPECT_EQ(c.changes[0], "RESTART: CourantFac modified from '0.15' to '0.1'");
  EXPECT_EQ(c.changes[1], "RESTART: TimeLimitCPU modified from '1e9' to '3600'");

  const gp::ParameterSet fixed =
      parse_ok("InitCondFile ics.hdf5\nTimeBegin 0\nTimeMax 1\nTimeBetSnapshot 0.1\nBoxSize 20\n",
               "new.param");
  c = gp::check_restart_changes(old_p, fixed);
  ASSERT_EQ(c.errors.size(), 1u);
  EXPECT_EQ(c.errors[0],
            "new.param:5: key 'BoxSize' may not change on restart: the checkpoint has '10', the "
            "parameter file '20'; restore the old value or restart from a snapshot (restart flag "
            "2)");
  const gp::ParameterSet unset = parse_ok(kMinimal, "new.param");
  c = gp::check_restart_changes(old_p, unset);
  ASSERT_EQ(c.errors.size(), 1u);
  EXPECT_NE(c.errors[0].find("the parameter file (not set)"), std::string::npos) << c.errors[0];
}

TEST(ParamsRestart, TimeMaxMayGrowButNotShrink) {
  const gp::ParameterSet old_p = parse_ok(kMinimal);
  const gp::ParameterSet longer =
      parse_ok("InitCondFile ics.hdf5\nTimeBegin 0\nTimeMax 2\nTimeBetSnapshot 0.1\n");
  gp::RestartCheck c = gp::check_restart_changes(old_p, longer);
  EXPECT_TRUE(c.ok());
  ASSERT_EQ(c.changes.size(), 1u);
  EXPECT_EQ(c.changes[0], "RESTART: TimeMax modified from '1' to '2'");
  c = gp::check_restart_changes(longer, old_p);
  ASSERT_EQ(c.errors.size(), 1u);
  EXPECT_EQ(c.errors[0],
            "run.param:3: key 'TimeMax' value '1' is smaller than the checkpointed '2': expected "
            "TimeMax >= 2 on restart");
}
