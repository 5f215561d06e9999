// Parameter parser: good input (syntax variants, defaults, lists) and every kind of bad input,
// with the exact messages users see.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "gadfly/base/types.hpp"
#include "gadfly/build_config.hpp"
#include "gadfly/params/parameters.hpp"

namespace fs = std::filesystem;
using gadfly::params::parse_file;
using gadfly::params::parse_text;
using gadfly::params::ParseResult;

namespace {

// The smallest valid file: the required keys plus a snapshot spacing.
const std::string kMinimal =
    "InitCondFile ics.hdf5\n"
    "TimeBegin 0\n"
    "TimeMax 1\n"
    "TimeBetSnapshot 0.1\n";

ParseResult parse(const std::string& text) {
  return parse_text(text, "run.param");
}

// The one error of a file, or a failure listing them all.
std::string only_error(const ParseResult& r) {
  EXPECT_EQ(r.errors.size(), 1u) << gadfly::params::format_errors(r);
  return r.errors.empty() ? std::string() : r.errors.front();
}

std::string all_errors(const ParseResult& r) {
  return gadfly::params::format_errors(r);
}

// A scratch directory per process: the tests run on 1, 2 and 3 ranks at once.
fs::path scratch_dir() {
  fs::path dir = fs::temp_directory_path() / ("gadfly_test_params_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

}  // namespace

TEST(ParamsParse, MinimalFileGetsDocumentedDefaults) {
  const ParseResult r = parse(kMinimal);
  ASSERT_TRUE(r.ok()) << all_errors(r);
  const auto& p = r.params;
  EXPECT_EQ(p.source_file(), "run.param");
  EXPECT_EQ(p.get_string("InitCondFile"), "ics.hdf5");
  EXPECT_EQ(p.get_string("OutputDir"), "output");
  EXPECT_EQ(p.get_string("SnapshotFileBase"), "snapshot");
  EXPECT_EQ(p.get_int("ICFormat"), 3);
  EXPECT_EQ(p.get_int("SnapFormat"), 3);
  EXPECT_EQ(p.get_int("NumFilesPerSnapshot"), 1);
  EXPECT_EQ(p.get_int("MaxFilesWithConcurrentIO"), 0);
  EXPECT_FALSE(p.get_bool("OutputListOn"));
  EXPECT_EQ(p.get_string("OutputListFilename"), "");
  EXPECT_DOUBLE_EQ(p.get_double("TimeOfFirstSnapshot"), 0.0);  // = TimeBegin
  EXPECT_DOUBLE_EQ(p.get_double("TimeBetStatistics"), 0.1);    // = TimeBetSnapshot
  EXPECT_DOUBLE_EQ(p.get_double("CourantFac"), 0.15);
  EXPECT_DOUBLE_EQ(p.get_double("MaxSizeTimestep"), 0.01);
  EXPECT_DOUBLE_EQ(p.get_double("MinSizeTimestep"), 0.0);
  EXPECT_DOUBLE_EQ(p.get_double("UnitLength_in_cm"), 3.085678e21);
  EXPECT_DOUBLE_EQ(p.get_double("UnitMass_in_g"), 1.989e43);
  EXPECT_DOUBLE_EQ(p.get_double("UnitVelocity_in_cm_per_s"), 1e5);
  EXPECT_DOUBLE_EQ(p.get_double("DesNumNgb"), 0.0);
  EXPECT_DOUBLE_EQ(p.get_double("MaxNumNgbDeviation"), 0.0);
  EXPECT_DOUBLE_EQ(p.get_double("ArtBulkViscConst"), 1.0);
  EXPECT_DOUBLE_EQ(p.get_double("GammaAdiabatic"), 5.0 / 3.0);
  EXPECT_FALSE(p.get_bool("SelfGravityOn"));
  EXPECT_EQ(p.get_int("ComovingIntegrationOn"), 0);
  EXPECT_DOUBLE_EQ(p.get_double("HubbleParam"), 1.0);
  EXPECT_DOUBLE_EQ(p.get_double("TopNodeFactor"), 32.0);
  EXPECT_DOUBLE_EQ(p.get_double("ActivePartFracForNewDomainDecomp"), 0.0);
  EXPECT_DOUBLE_EQ(p.get_double("DomainImbalanceTolerance"), 1.1);
  EXPECT_DOUBLE_EQ(p.get_double("DomainCountSlack"), 0.1);
  EXPECT_DOUBLE_EQ(p.get_double("TimeLimitCPU"), 1e9);
  EXPECT_DOUBLE_EQ(p.get_double("FlushCpuTimeDiff"), 0.0);
  EXPECT_EQ(p.get_int("MaxMemSize"), 0);
  EXPECT_DOUBLE_EQ(p.get_double("InitGasTemp"), 0.0);
  EXPECT_DOUBLE_EQ(p.get_double("MinEgySpec"), 0.0);
  EXPECT_DOUBLE_EQ(p.get_double("MinGasTemp"), 0.0);
  // BoxSize stays unset: the IC header decides.
  EXPECT_FALSE(p.has_value("BoxSize"));
  EXPECT_TRUE(p.get_doubles("BoxSize").empty());
  EXPECT_TRUE(p.is_set("InitCondFile"));
  EXPECT_FALSE(p.is_set("OutputDir"));
  EXPECT_TRUE(p.has_value("OutputDir"));
  EXPECT_EQ(p.line_of("TimeMax"), 3);
  EXPECT_EQ(p.line_of("OutputDir"), 0);
}

TEST(ParamsParse, CommentsEqualsSignsAndTrailingWords) {
  const std::string text =
      "% GADGET-2 comment\n"
      "# GADGET-4 comment\n"
      "\n"
      "   \t\n"
      "InitCondFile   ics/box     % the ICs\n"
      "OutputDir = out_dir\n"
      "SnapshotFileBase=snap\n"
      "TimeBegin= 0.5  start time, words ignored\n"
      "TimeMax =2.0#end\n"
      "TimeBetSnapshot\t0.25\t\n"
      "CourantFac 0.2 ignored words here\n"
      "NumFilesPerSnapshot 4 % four files\n"
      "MaxMemSize    2000\n"
      "DesNumNgb 57.5\n";
  const ParseResult r = parse(text);
  ASSERT_TRUE(r.ok()) << all_errors(r);
  const auto& p = r.params;
  EXPECT_EQ(p.get_string("InitCondFile"), "ics/box");
  EXPECT_EQ(p.get_string("OutputDir"), "out_dir");
  EXPECT_EQ(p.get_string("SnapshotFileBase"), "snap");
  EXPECT_DOUBLE_EQ(p.get_double("TimeBegin"), 0.5);
  EXPECT_DOUBLE_EQ(p.get_double("TimeMax"), 2.0);
  EXPECT_DOUBLE_EQ(p.get_double("TimeBetSnapshot"), 0.25);
  EXPECT_DOUBLE_EQ(p.get_double("CourantFac"), 0.2);
  EXPECT_EQ(p.get_int("NumFilesPerSnapshot"), 4);
  EXPECT_EQ(p.get_int("MaxMemSize"), 2000);
  EXPECT_DOUBLE_EQ(p.get_double("DesNumNgb"), 57.5);
  EXPECT_DOUBLE_EQ(p.get_double("TimeOfFirstSnapshot"), 0.5);
  EXPECT_EQ(p.line_of("InitCondFile"), 5);
}

TEST(ParamsParse, WindowsLineEndsAndByteOrderMark) {
  std::string text = "\xEF\xBB\xBF" + kMinimal;
  std::string crlf;
  for (char c : text) crlf += (c == '\n') ? std::string("\r\n") : std::string(1, c);
  const ParseResult r = parse(crlf);
  ASSERT_TRUE(r.ok()) << all_errors(r);
  EXPECT_EQ(r.params.get_string("InitCondFile"), "ics.hdf5");
  EXPECT_DOUBLE_EQ(r.params.get_double("TimeMax"), 1.0);
}

TEST(ParamsParse, NumberForms) {
  const ParseResult r = parse(kMinimal +
                              "CourantFac .5\nMaxSizeTimestep 5.\nMinSizeTimestep 1E-6\n"
                              "UnitMass_in_g +1.989e+43\nTopNodeFactor 3\n");
  ASSERT_TRUE(r.ok()) << all_errors(r);
  EXPECT_DOUBLE_EQ(r.params.get_double("CourantFac"), 0.5);
  EXPECT_DOUBLE_EQ(r.params.get_double("MaxSizeTimestep"), 5.0);
  EXPECT_DOUBLE_EQ(r.params.get_double("MinSizeTimestep"), 1e-6);
  EXPECT_DOUBLE_EQ(r.params.get_double("UnitMass_in_g"), 1.989e43);
  EXPECT_DOUBLE_EQ(r.params.get_double("TopNodeFactor"), 3.0);
}

TEST(ParamsParse, BoxSizeTakesOneOrThreeValues) {
  ParseResult r = parse(kMinimal + "BoxSize 100.0 % a cube\n");
  ASSERT_TRUE(r.ok()) << all_errors(r);
  EXPECT_EQ(r.params.get_doubles("BoxSize"), std::vector<double>({100.0}));
  EXPECT_TRUE(r.params.is_set("BoxSize"));

  r = parse(kMinimal + "BoxSize 1 2 3 side lengths in kpc\n");
  ASSERT_TRUE(r.ok()) << all_errors(r);
  EXPECT_EQ(r.params.get_doubles("BoxSize"), std::vector<double>({1.0, 2.0, 3.0}));

  r = parse(kMinimal + "BoxSize = 1,2.5, 3\n");
  ASSERT_TRUE(r.ok()) << all_errors(r);
  EXPECT_EQ(r.params.get_doubles("BoxSize"), std::vector<double>({1.0, 2.5, 3.0}));
}

TEST(ParamsParse, BoxSizeWithTwoOrFourValuesOrNonPositiveRefused) {
  EXPECT_EQ(only_error(parse(kMinimal + "BoxSize 1 2\n")),
            "run.param:5: key 'BoxSize' value '1 2' has 2 values: expected 1 or 3 values");
  EXPECT_EQ(only_error(parse(kMinimal + "BoxSize 1 2 3 4\n")),
            "run.param:5: key 'BoxSize' value '1 2 3 4' has 4 values: expected 1 or 3 values");
  EXPECT_EQ(only_error(parse(kMinimal + "BoxSize 1 -2 3\n")),
            "run.param:5: key 'BoxSize' value '1 -2 3' out of range: expected each value >= 0");
  // 0 means open boundaries (GADGET-4 files of isolated runs carry it), but not on some axes.
  EXPECT_TRUE(parse(kMinimal + "BoxSize 0\n").ok());
  EXPECT_EQ(only_error(parse(kMinimal + "BoxSize 1 0 1\n")),
            "run.param:5: key 'BoxSize' value '1 0 1': expected every side > 0 (periodic) or "
            "0 (open boundaries)");
  EXPECT_EQ(only_error(parse(kMinimal + "BoxSize 1 2x 3\n")),
            "run.param:5: key 'BoxSize' value '2x' has trailing characters 'x' after the number: "
            "expected a floating-point number");
  EXPECT_EQ(only_error(parse(kMinimal + "BoxSize 1 nan 3\n")),
            "run.param:5: key 'BoxSize' value 'nan' is not finite: expected a floating-point "
            "number");
}

TEST(ParamsParse, UnknownKeySuggestsTheClosestKey) {
  EXPECT_EQ(only_error(parse(kMinimal + "TimeBetSnapshots 0.1\n")),
            "run.param:5: unknown key 'TimeBetSnapshots' (did you mean 'TimeBetSnapshot'?)");
  EXPECT_EQ(only_error(parse(kMinimal + "courantfac 0.1\n")),
            "run.param:5: unknown key 'courantfac' (did you mean 'CourantFac'?)");
  EXPECT_EQ(only_error(parse(kMinimal + "WakeUpFactr 4\n")),
            "run.param:5: unknown key 'WakeUpFactr' (did you mean 'WakeUpFactor'?)");
  EXPECT_EQ(
      only_error(parse(kMinimal + "SomethingElseEntirely 1\n")),
      "run.param:5: unknown key 'SomethingElseEntirely' (docs/parameters.md lists every key)");
}

TEST(ParamsParse, GadgetOnlyKeysExplainWhatToDo) {
  EXPECT_EQ(only_error(parse(kMinimal + "PeriodicBoundariesOn 1\n")),
            "run.param:5: unknown key 'PeriodicBoundariesOn' (GADGET-2 key: gadfly makes the box "
            "periodic when BoxSize > 0)");
  EXPECT_NE(only_error(parse(kMinimal + "EnergyFile energy.txt\n")).find("remove it"),
            std::string::npos);
}

TEST(ParamsParse, OutOfRangeNamesLineKeyValueAndRange) {
  EXPECT_EQ(only_error(parse(kMinimal + "\n\nCourantFac 0.0\n")),
            "run.param:7: key 'CourantFac' value '0.0' out of range: expected 0 < value <= 1");
  EXPECT_EQ(only_error(parse(kMinimal + "CourantFac 1.5\n")),
            "run.param:5: key 'CourantFac' value '1.5' out of range: expected 0 < value <= 1");
  EXPECT_EQ(only_error(parse(kMinimal + "NumFilesPerSnapshot 0\n")),
            "run.param:5: key 'NumFilesPerSnapshot' value '0' out of range: expected value >= 1");
  EXPECT_EQ(only_error(parse(kMinimal + "GammaAdiabatic 1\n")),
            "run.param:5: key 'GammaAdiabatic' value '1' out of range: expected value > 1");
  EXPECT_EQ(only_error(parse(kMinimal + "ViscositySwitch 3\n")),
            "run.param:5: key 'ViscositySwitch' value '3' not allowed: expected one of 0, 1, 2");
  EXPECT_EQ(only_error(parse(kMinimal + "MinSizeTimestep -1e-3\n")),
            "run.param:5: key 'MinSizeTimestep' value '-1e-3' out of range: expected value >= 0");
  EXPECT_TRUE(parse(kMinimal + "CourantFac 1\n").ok());  // the upper bound is inclusive
}

TEST(ParamsParse, NonNumbersRefused) {
  const std::string text =
      "InitCondFile ics.hdf5\nTimeBegin 0\nTimeBetSnapshot 0.1\n\n\n\n\n\nTimeMax abc\n";
  EXPECT_EQ(only_error(parse(text)),
            "run.param:9: key 'TimeMax' value 'abc' is not a number: expected a floating-point "
            "number");
  EXPECT_EQ(only_error(parse(kMinimal + "CourantFac 1.0x\n")),
            "run.param:5: key 'CourantFac' value '1.0x' has trailing characters 'x' after the "
            "number: expected a floating-point number");
  EXPECT_EQ(only_error(parse(kMinimal + "CourantFac 0.1,\n")),
            "run.param:5: key 'CourantFac' value '0.1,' has trailing characters ',' after the "
            "number: expected a floating-point number");
  // strtod would read these; a parameter file should not.
  EXPECT_EQ(only_error(parse(kMinimal + "MaxHsml 0x10\n")),
            "run.param:5: key 'MaxHsml' value '0x10' has trailing characters 'x10' after the "
            "number: expected a floating-point number");
  EXPECT_EQ(only_error(parse(kMinimal + "MaxHsml 1e\n")),
            "run.param:5: key 'MaxHsml' value '1e' has trailing characters 'e' after the "
            "number: expected a floating-point number");
  EXPECT_EQ(only_error(parse(kMinimal + "MaxHsml .\n")),
            "run.param:5: key 'MaxHsml' value '.' is not a number: expected a floating-point "
            "number");
}

TEST(ParamsParse, InfinityAndNanRefused) {
  for (const char* v : {"inf", "-inf", "+Inf", "infinity", "nan", "NaN", "nan(0x1)"}) {
    EXPECT_EQ(only_error(parse(kMinimal + "MaxHsml " + v + "\n")),
              std::string("run.param:5: key 'MaxHsml' value '") + v +
                  "' is not finite: expected a floating-point number");
  }
  EXPECT_EQ(only_error(parse(kMinimal + "MaxHsml 1e999\n")),
            "run.param:5: key 'MaxHsml' value '1e999' is too large for a double: expected a "
            "finite floating-point number");
  EXPECT_EQ(only_error(parse(kMinimal + "MaxHsml 1e-999\n")),
            "run.param:5: key 'MaxHsml' value '1e-999' is too small for a double (it would "
            "become 0): expected a floating-point number");
}

TEST(ParamsParse, IntegerKeysRefuseNonIntegers) {
  EXPECT_EQ(only_error(parse(kMinimal + "NumFilesPerSnapshot 1.5\n")),
            "run.param:5: key 'NumFilesPerSnapshot' value '1.5' is not an integer: expected an "
            "integer (no '.' or exponent)");
  EXPECT_EQ(only_error(parse(kMinimal + "NumFilesPerSnapshot 2.0\n")),
            "run.param:5: key 'NumFilesPerSnapshot' value '2.0' is not an integer: expected an "
            "integer (no '.' or exponent)");
  EXPECT_EQ(only_error(parse(kMinimal + "MaxMemSize 1e3\n")),
            "run.param:5: key 'MaxMemSize' value '1e3' is not an integer: expected an integer "
            "(no '.' or exponent)");
  EXPECT_EQ(only_error(parse(kMinimal + "MaxMemSize four\n")),
            "run.param:5: key 'MaxMemSize' value 'four' is not a number: expected an integer");
  EXPECT_EQ(only_error(parse(kMinimal + "MaxMemSize 12MB\n")),
            "run.param:5: key 'MaxMemSize' value '12MB' has trailing characters 'MB' after the "
            "number: expected an integer");
  EXPECT_EQ(only_error(parse(kMinimal + "MaxMemSize 99999999999999999999\n")),
            "run.param:5: key 'MaxMemSize' value '99999999999999999999' is too large: expected "
            "a 64-bit integer");
}

TEST(ParamsParse, FlagsAreZeroOrOne) {
  EXPECT_EQ(only_error(parse(kMinimal + "OutputListOn 2\n")),
            "run.param:5: key 'OutputListOn' value '2' not allowed: expected 0 or 1");
  EXPECT_EQ(only_error(parse(kMinimal + "EnergyEntropySwitch yes\n")),
            "run.param:5: key 'EnergyEntropySwitch' value 'yes' is not a number: expected "
            "an integer");
  const ParseResult r = parse(kMinimal + "EnergyEntropySwitch 1\n");
  ASSERT_TRUE(r.ok()) << all_errors(r);
  EXPECT_TRUE(r.params.get_bool("EnergyEntropySwitch"));
  EXPECT_EQ(r.params.get_int("EnergyEntropySwitch"), 1);
}

TEST(ParamsParse, UnimplementedPhysicsRefusedWithClearMessage) {
  // Self-gravity acts in 3D builds and is refused by name in 1D and 2D builds.
  if (gadfly::kDim == 3)
    EXPECT_TRUE(parse(kMinimal + "SelfGravityOn 1\n").ok());
  else
    EXPECT_EQ(only_error(parse(kMinimal + "SelfGravityOn 1\n")),
              "run.param:5: key 'SelfGravityOn' value '1' refused: self-gravity needs a 3D "
              "build (GADFLY_DIM 3); this build is " +
                  std::to_string(gadfly::kDim) + "D");
  EXPECT_TRUE(parse(kMinimal + "SelfGravityOn 0\nComovingIntegrationOn 0\n").ok());
}

TEST(ParamsParse, ComovingRunsNeedScaleFactorsAndMatter) {
  // TimeBegin 0 is no scale factor (nor TimeOfFirstSnapshot, which defaults to it),
  // TimeBetSnapshot 0.1 (and TimeBetStatistics from it) no factor, and Omega0 defaults to 0.
  const ParseResult r = parse(kMinimal + "ComovingIntegrationOn 1\n");
  ASSERT_EQ(r.errors.size(), 5u) << all_errors(r);
  EXPECT_EQ(r.errors[0],
            "run.param:2: key 'TimeBegin' is 0.000000 but ComovingIntegrationOn is 1: it is a "
            "scale factor; expected > 0");
  EXPECT_NE(r.errors[1].find("'TimeOfFirstSnapshot'"), std::string::npos);
  EXPECT_EQ(r.errors[2],
            "run.param:4: key 'TimeBetSnapshot' is 0.100000 but ComovingIntegrationOn is 1: it "
            "is the factor in a from one output to the next (GADGET); expected > 1");
  EXPECT_NE(r.errors[3].find("'TimeBetStatistics'"), std::string::npos);
  EXPECT_EQ(r.errors[4],
            "run.param: key 'Omega0' is 0.000000 but ComovingIntegrationOn is 1: expected the "
            "matter density parameter, > 0");
  EXPECT_TRUE(parse("InitCondFile ics.hdf5\nTimeBegin 0.02\nTimeMax 1\nTimeBetSnapshot 2\n"
                    "ComovingIntegrationOn 1\nOmega0 0.3\nOmegaLambda 0.7\n")
                  .ok());
}

TEST(ParamsParse, GravityOutputsNeedGravity) {
  EXPECT_EQ(only_error(parse(kMinimal + "OutputPotential 1\n")),
            "run.param:5: key 'OutputPotential' is 1 but nothing gravitates: expected "
            "SelfGravityOn 1 or an external field");
  EXPECT_TRUE(parse(kMinimal + "OutputPotential 1\nExternalAcceleration 0 -1 0\n").ok());
  // An external potential takes its own keys, positive, and no others.
  EXPECT_EQ(only_error(parse(kMinimal + "ExternalPotentialType 3\nExternalPotentialMass 1\n"
                                        "ExternalPotentialScaleRadius 0.1\n")),
            "run.param:5: ExternalPotentialType 3 (NFW) needs ExternalPotentialConcentration > 0");
  EXPECT_EQ(only_error(parse(kMinimal + "ExternalPotentialType 1\nExternalPotentialMass 1\n"
                                        "ExternalPotentialConcentration 5\n")),
            "run.param:7: key 'ExternalPotentialConcentration' acts on nothing with "
            "ExternalPotentialType 1 (point mass): remove the line");
  EXPECT_TRUE(parse(kMinimal + "ExternalPotentialType 1\nExternalPotentialMass 1\n"
                               "ExternalPotentialSoftening 0.1\n")
                  .ok());
  if (gadfly::kDim == 3) {
    EXPECT_TRUE(parse(kMinimal + "OutputAcceleration 1\nSelfGravityOn 1\n").ok());
  }
}

TEST(ParamsParse, AdaptiveGasSofteningNeedsSelfGravity) {
  EXPECT_EQ(only_error(parse(kMinimal + "AdaptiveGasSoftening 1\n")),
            "run.param:5: key 'AdaptiveGasSoftening' is 1 but SelfGravityOn is 0: adaptive "
            "softening acts on self-gravity only; expected SelfGravityOn 1");
  if (gadfly::kDim == 3) {
    EXPECT_TRUE(parse(kMinimal + "AdaptiveGasSoftening 1\nSelfGravityOn 1\n").ok());
  }
}

TEST(ParamsParse, KeysOfTheOtherHydroSchemeRefused) {
  // A key only the other scheme reads acts on nothing here: refused unless it holds its default
  // (parameters-usedvalues of the other build lists every key with its value).
  if constexpr (gadfly::config::kHydro == gadfly::config::HydroKind::SPH) {
    EXPECT_EQ(only_error(parse(kMinimal + "MfmEntropicSwitch 0\n")),
              "run.param:5: key 'MfmEntropicSwitch' acts on MFM builds only, and this build is "
              "SPH (GADFLY_HYDRO): remove the line, or run a GADFLY_HYDRO=MFM build");
    EXPECT_TRUE(parse(kMinimal + "MfmEntropicSwitch 1\nViscositySwitch 2\n").ok());
  } else {
    EXPECT_EQ(only_error(parse(kMinimal + "ViscositySwitch 2\n")),
              "run.param:5: key 'ViscositySwitch' acts on SPH builds only, and this build is "
              "MFM (GADFLY_HYDRO): remove the line, or run a GADFLY_HYDRO=SPH build");
    EXPECT_TRUE(parse(kMinimal + "ViscositySwitch 1\nMfmEntropicSwitch 0\n").ok());
  }
}

TEST(ParamsParse, TreePmKeysNeedTheMesh) {
  EXPECT_EQ(only_error(parse(kMinimal + "PMGRID 32\n")),
            "run.param:5: key 'PMGRID' is > 0 but SelfGravityOn is 0: the PM mesh computes "
            "self-gravity; expected SelfGravityOn 1 or PMGRID 0");
  EXPECT_EQ(only_error(parse(kMinimal + "ASMTH 2\n")),
            "run.param:5: key 'ASMTH' acts on TreePM only, and PMGRID is 0: expected PMGRID > 0 "
            "or no such line");
  EXPECT_TRUE(parse(kMinimal + "RCUT 7\n").ok());  // the default: inert
  EXPECT_EQ(only_error(parse(kMinimal + "MaxRMSDisplacementFac 0.1\n")),
            "run.param:5: key 'MaxRMSDisplacementFac' acts on TreePM only, and PMGRID is 0: "
            "expected PMGRID > 0 or no such line");
  if (gadfly::kDim == 3) {
    EXPECT_TRUE(parse(kMinimal + "SelfGravityOn 1\nPMGRID 32\nASMTH 2\nRCUT 5\n").ok());
  }
}

TEST(ParamsParse, TreeDomainUpdateFrequencyNeedsSelfGravity) {
  EXPECT_EQ(only_error(parse(kMinimal + "TreeDomainUpdateFrequency 0.3\n")),
            "run.param:5: key 'TreeDomainUpdateFrequency' is 0.3 but SelfGravityOn is 0: it sets "
            "how often the gravity tree is rebuilt; expected SelfGravityOn 1 or no such line");
  // The default and 0 (a new tree at every sync point) are what a run without a tree does.
  EXPECT_TRUE(parse(kMinimal + "TreeDomainUpdateFrequency 0.1\n").ok());
  EXPECT_TRUE(parse(kMinimal + "TreeDomainUpdateFrequency 0\n").ok());
  if (gadfly::kDim == 3) {
    EXPECT_TRUE(parse(kMinimal + "TreeDomainUpdateFrequency 0.3\nSelfGravityOn 1\n").ok());
  }
}

TEST(ParamsParse, KeysNotImplementedYetRefusedByName) {
  // GADGET-4 keys whose module does not exist yet: refused, never accepted and ignored.
  EXPECT_EQ(only_error(parse(kMinimal + "SofteningMaxPhysClass1 0.5\n")),
            "run.param:5: key 'SofteningMaxPhysClass1' acts in comoving runs only, and "
            "ComovingIntegrationOn is 0: expected ComovingIntegrationOn 1 or no such line");
  EXPECT_EQ(only_error(parse(kMinimal + "ICVelocitiesArePeculiar 1\n")),
            "run.param:5: key 'ICVelocitiesArePeculiar' is 1 but ComovingIntegrationOn is 0: the "
            "velocity convention is that of comoving ICs; expected ComovingIntegrationOn 1 or no "
            "such line");
  for (const char* key : {"ErrTolThetaMax", "MinGasHsmlFractional", "Hubble"}) {
    const std::string e = only_error(parse(kMinimal + key + " 1\n"));
    EXPECT_NE(e.find(std::string("key '") + key + "': not implemented yet ("), std::string::npos)
        << e;
    EXPECT_EQ(gadfly::params::find_key(key), nullptr);  // not in the schema either
  }
}

TEST(ParamsParse, IcFormatsBinaryAndHdf5SnapshotsHdf5Only) {
  for (const char* f : {"1", "2", "3"}) {
    const ParseResult r = parse(kMinimal + "ICFormat " + f + "\n");
    EXPECT_TRUE(r.errors.empty()) << (r.errors.empty() ? "" : r.errors[0]);
  }
  EXPECT_EQ(only_error(parse(kMinimal + "ICFormat 0\n")),
            "run.param:5: key 'ICFormat' value '0' not allowed: expected one of 1, 2, 3");
  EXPECT_EQ(only_error(parse(kMinimal + "ICFormat 4\n")),
            "run.param:5: key 'ICFormat' value '4' not allowed: expected one of 1, 2, 3");
  EXPECT_EQ(only_error(parse(kMinimal + "SnapFormat 4\n")),
            "run.param:5: key 'SnapFormat' value '4' not allowed: expected 3");
}

TEST(ParamsParse, SnapshotBaseWithoutDotOrSlash) {
  for (const char* v : {"snap.hdf5", "dir/snap", "./snap"}) {
    const std::string e = only_error(parse(kMinimal + "SnapshotFileBase " + v + "\n"));
    EXPECT_EQ(e.rfind(std::string("run.param:5: key 'SnapshotFileBase' value '") + v +
                          "' refused: the snapshot base name must not contain '.' or '/'",
                      0),
              0u)
        << e;
  }
}

TEST(ParamsParse, DuplicateKeyNamesBothLines) {
  const ParseResult r = parse(kMinimal + "CourantFac 0.1\nCourantFac 0.2\n");
  EXPECT_EQ(only_error(r),
            "run.param:6: duplicate key 'CourantFac': first given on line 5, again on line 6 "
            "(keep one)");
  // A duplicate of a key whose first value was bad is still a duplicate.
  EXPECT_EQ(parse(kMinimal + "CourantFac x\nCourantFac 0.2\n").errors.size(), 2u);
}

TEST(ParamsParse, MissingRequiredKeysNameTheFile) {
  const ParseResult r = parse("TimeBegin 0\nTimeMax 1\nTimeBetSnapshot 0.1\n");
  EXPECT_EQ(only_error(r),
            "run.param: missing required key 'InitCondFile' (a string: initial-conditions file "
            "(HDF5: with or without .hdf5))");
  const ParseResult none = parse("% only a comment\n");
  EXPECT_EQ(none.errors.size(), 4u) << all_errors(none);  // three required + TimeBetSnapshot
}

TEST(ParamsParse, KeyWithoutValue) {
  EXPECT_EQ(only_error(parse(kMinimal + "CourantFac\n")),
            "run.param:5: key 'CourantFac' has no value: expected a floating-point number");
  EXPECT_EQ(only_error(parse(kMinimal + "OutputDir =   % nothing\n")),
            "run.param:5: key 'OutputDir' has no value: expected a string");
  EXPECT_EQ(only_error(parse(kMinimal + "BoxSize\n")),
            "run.param:5: key 'BoxSize' has no value: expected a list of 1 or 3 floating-point "
            "numbers");
  EXPECT_EQ(only_error(parse(kMinimal + "= 5\n")),
            "run.param:5: line starts with '=': expected 'Key value'");
}

TEST(ParamsParse, CrossKeyChecks) {
  EXPECT_EQ(only_error(parse("InitCondFile a\nTimeBegin 2\nTimeMax 1\nTimeBetSnapshot 0.1\n")),
            "run.param:3: key 'TimeMax' value '1' is smaller than TimeBegin = 2 (line 2): "
            "expected TimeMax >= TimeBegin");
  EXPECT_TRUE(parse("InitCondFile a\nTimeBegin 1\nTimeMax 1\nTimeBetSnapshot 0.1\n").ok());
  EXPECT_EQ(only_error(parse(kMinimal + "MinSizeTimestep 0.1\nMaxSizeTimestep 0.01\n")),
            "run.param:5: key 'MinSizeTimestep' value '0.1' is larger than MaxSizeTimestep = "
            "0.01: expected MinSizeTimestep <= MaxSizeTimestep");
  // A bad value is reported once, not again by the cross-key check.
  EXPECT_EQ(only_error(parse("InitCondFile a\nTimeBegin 2\nTimeMax x\nTimeBetSnapshot 0.1\n")),
            "run.param:3: key 'TimeMax' value 'x' is not a number: expected a floating-point "
            "number");
}

TEST(ParamsParse, SnapshotSpacingOrOutputList) {
  const std::string base = "InitCondFile a\nTimeBegin 0\nTimeMax 1\n";
  EXPECT_EQ(only_error(parse(base)),
            "run.param: missing required key 'TimeBetSnapshot' (a floating-point number: time "
            "between snapshots; required unless OutputListOn = 1)");
  EXPECT_EQ(only_error(parse(base + "OutputListOn 1\nTimeBetStatistics 0.1\n")),
            "run.param:4: key 'OutputListOn' is 1 but OutputListFilename is not given: expected "
            "the name of a file with one output time per line");
  EXPECT_EQ(only_error(parse(base + "OutputListOn 1\nOutputListFilename times.txt\n")),
            "run.param: missing required key 'TimeBetStatistics' (a floating-point number: time "
            "between entries of energy.txt; needed when OutputListOn = 1 and TimeBetSnapshot is "
            "not given)");
  const ParseResult r =
      parse(base + "OutputListOn 1\nOutputListFilename times.txt\nTimeBetStatistics 0.05\n");
  ASSERT_TRUE(r.ok()) << all_errors(r);
  EXPECT_FALSE(r.params.has_value("TimeBetSnapshot"));
  EXPECT_THROW(r.params.get_double("TimeBetSnapshot"), std::logic_error);
  EXPECT_DOUBLE_EQ(r.params.get_double("TimeBetStatistics"), 0.05);
  EXPECT_EQ(only_error(parse(kMinimal + "TimeBetStatistics 0\n")),
            "run.param:5: key 'TimeBetStatistics' value '0' out of range: expected value > 0");
}

TEST(ParamsParse, AllProblemsReportedAtOnceInLineOrder) {
  const std::string text =
      "InitCondFile ics\n"
      "TimeBegin 0\n"
      "TimeMax 1\n"
      "TimeBetSnapshots 0.1\n"  // 4: unknown (and TimeBetSnapshot then missing)
      "CourantFac 0.0\n"        // 5: range
      "MaxMemSize 1.5\n"        // 6: not an integer
      "TimeMax 2\n"             // 7: duplicate
      "BoxSize 1 2\n"           // 8: count
      "ErrTolThetaMax 1\n";     // 9: refused (not implemented)
  const ParseResult r = parse(text);
  ASSERT_EQ(r.errors.size(), 7u) << all_errors(r);
  EXPECT_EQ(r.errors[0].rfind("run.param:4: unknown key 'TimeBetSnapshots'", 0), 0u);
  EXPECT_EQ(r.errors[1].rfind("run.param:5: key 'CourantFac'", 0), 0u);
  EXPECT_EQ(r.errors[2].rfind("run.param:6: key 'MaxMemSize'", 0), 0u);
  EXPECT_EQ(r.errors[3].rfind("run.param:7: duplicate key 'TimeMax'", 0), 0u);
  EXPECT_EQ(r.errors[4].rfind("run.param:8: key 'BoxSize'", 0), 0u);
  EXPECT_EQ(r.errors[5].rfind("run.param:9: key 'ErrTolThetaMax'", 0), 0u);
  EXPECT_EQ(r.errors[6].rfind("run.param: missing required key 'TimeBetSnapshot'", 0), 0u);

  const std::string block = gadfly::params::format_errors(r);
  EXPECT_EQ(block.rfind("7 problems in file run.param:\nrun.param:4: unknown key", 0), 0u) << block;
  EXPECT_EQ(std::count(block.begin(), block.end(), '\n'), 8);
}

TEST(ParamsParse, FormatErrorsSingularAndEmpty) {
  EXPECT_EQ(gadfly::params::format_errors(parse(kMinimal)), "");
  EXPECT_EQ(gadfly::params::format_errors(parse(kMinimal + "CourantFac 2\n")),
            "1 problem in file run.param:\nrun.param:5: key 'CourantFac' value '2' out of range: "
            "expected 0 < value <= 1\n");
}

TEST(ParamsParse, EmptyAndBinaryText) {
  EXPECT_EQ(only_error(parse("")),
            "run.param: the parameter file is empty: expected lines 'Key value'");
  EXPECT_EQ(only_error(parse(" \n\t\n")),
            "run.param: the parameter file is empty: expected lines 'Key value'");
  EXPECT_EQ(only_error(parse(kMinimal + std::string("\x7f"
                                                    "ELF\x02\x01",
                                                    6))),
            "run.param:5: byte 0x7f is not text: this looks like a binary file, not a parameter "
            "file");
  EXPECT_EQ(only_error(parse(std::string("Init\0Cond", 9))),
            "run.param:1: byte 0x00 is not text: this looks like a binary file, not a parameter "
            "file");
}

TEST(ParamsParseFile, ReadsAFile) {
  const fs::path file = scratch_dir() / "good.param";
  std::ofstream(file) << kMinimal << "BoxSize 10\n";
  const ParseResult r = parse_file(file.string());
  ASSERT_TRUE(r.ok()) << all_errors(r);
  EXPECT_EQ(r.params.source_file(), file.string());
  EXPECT_EQ(r.params.get_doubles("BoxSize"), std::vector<double>({10.0}));
  fs::remove_all(file.parent_path());
}

TEST(ParamsParseFile, MissingFileDirectoryEmptyAndBinary) {
  const fs::path dir = scratch_dir();
  EXPECT_EQ(only_error(parse_file((dir / "nope.param").string())),
            "cannot open parameter file '" + (dir / "nope.param").string() +
                "': No such file or directory");
  EXPECT_EQ(only_error(parse_file(dir.string())),
            "cannot read parameter file '" + dir.string() + "': it is a directory, not a file");

  const fs::path empty = dir / "empty.param";
  std::ofstream(empty).close();
  EXPECT_EQ(only_error(parse_file(empty.string())),
            empty.string() + ": the parameter file is empty: expected lines 'Key value'");

  const fs::path binary = dir / "ics.hdf5";
  std::ofstream(binary, std::ios::binary) << std::string("\x89HDF\r\n\x1a\n\0\0\0", 11);
  const std::string e = only_error(parse_file(binary.string()));
  EXPECT_EQ(e, binary.string() +
                   ":2: byte 0x1a is not text: this looks like a binary file, not a parameter "
                   "file");
  fs::remove_all(dir);
}

TEST(ParamsGetters, MisuseIsAProgrammingError) {
  const ParseResult r = parse(kMinimal);
  ASSERT_TRUE(r.ok());
  EXPECT_THROW(r.params.get_double("NoSuchKey"), std::logic_error);
  EXPECT_THROW(r.params.get_int("CourantFac"), std::logic_error);
  EXPECT_THROW(r.params.get_double("NumFilesPerSnapshot"), std::logic_error);
  EXPECT_THROW(r.params.get_string("TimeMax"), std::logic_error);
  EXPECT_THROW(r.params.get_doubles("TimeMax"), std::logic_error);
  EXPECT_THROW(r.params.get_bool("NumFilesPerSnapshot"), std::logic_error);
  EXPECT_THROW(r.params.is_set("NoSuchKey"), std::logic_error);
  EXPECT_THROW(gadfly::params::ParameterSet().get_double("TimeMax"), std::logic_error);
}
