// Restart files, particle part: every column of the store comes back bit for bit, no column of
// the store escapes the iteration the writer uses, and damaged or foreign files are refused by
// name. Each rank writes and reads its own file (the restart layout: one file per rank).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <stdlib.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "expect_contains.hpp"
#include "gadfly/base/error.hpp"
#include "gadfly/core/run_state.hpp"
#include "gadfly/io/restart_file.hpp"
#include "gadfly/io/snapshot_writer.hpp"
#include "gadfly/mpi/communicator.hpp"

namespace fs = std::filesystem;
using gadfly::InputError;
using gadfly::io::read_restart_file;
using gadfly::io::RestartOrigin;
using gadfly::io::write_restart_file;
using gadfly::mpi::Communicator;
using gadfly::particles::ParticleStore;

namespace {

// A store with every optional column set and every byte of every column set from its name and
// position. Bytes below 0x40 keep every double and float finite (the top byte holds the sign
// and the high exponent bits), so comparisons need no NaN handling.
ParticleStore filled_store(std::size_t n, std::size_t n_gas, int seed) {
  ParticleStore p;
  p.with_pm = p.with_rho_sync = p.with_velocity_gradient = true;
  p.resize(n, n_gas);
  int column = 0;
  auto fill = [&](const char*, auto& c) {
    auto* bytes = reinterpret_cast<unsigned char*>(c.data());
    const std::size_t size = c.size() * sizeof(c[0]);
    for (std::size_t k = 0; k < size; ++k) bytes[k] = (k * 7 + column * 31 + seed * 13) % 0x40;
    ++column;
  };
  p.for_each_column(fill);
  p.for_each_gas_column(fill);
  return p;
}

// Every column's bytes, by name ("all/" or "gas/" and the column's name).
std::map<std::string, std::vector<unsigned char>> column_bytes(ParticleStore& p) {
  std::map<std::string, std::vector<unsigned char>> out;
  auto take = [&](const std::string& set) {
    return [&out, set](const char* name, auto& c) {
      const auto* b = reinterpret_cast<const unsigned char*>(c.data());
      out[set + name].assign(b, b + c.size() * sizeof(c[0]));
    };
  };
  p.for_each_column(take("all/"));
  p.for_each_gas_column(take("gas/"));
  return out;
}

class RestartTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/gadfly_restart_XXXXXX";
    dir = mkdtemp(tmpl);
    path = dir + "/restart." + std::to_string(comm.rank()) + ".hdf5";
  }
  void TearDown() override {
    EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);  // every handle closed
    fs::remove_all(dir);
  }
  // Run the HDF5 C call f on the file at path, opened read-write (to damage it).
  template <class F>
  void edit_file(F f) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    f(file);
    H5Fclose(file);
  }
  std::string read_error(ParticleStore& q) {
    try {
      read_restart_file(path, q);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  }
  Communicator comm;
  std::string dir, path;
};

TEST_F(RestartTest, RoundTripRestoresEveryColumnBitwise) {
  const std::size_t n = 37 + comm.rank(), n_gas = 20;  // ranks hold different counts
  ParticleStore p = filled_store(n, n_gas, comm.rank());
  write_restart_file(path, p, RestartOrigin{comm.rank(), comm.size()});
  EXPECT_FALSE(fs::exists(dir + "/.restart." + std::to_string(comm.rank()) + ".hdf5.tmp"));

  ParticleStore q;
  q.with_pm = q.with_rho_sync = q.with_velocity_gradient = true;
  const RestartOrigin origin = read_restart_file(path, q);
  EXPECT_EQ(origin.rank, comm.rank());
  EXPECT_EQ(origin.num_ranks, comm.size());
  ASSERT_EQ(q.size(), n);
  ASSERT_EQ(q.n_gas(), n_gas);
  const auto want = column_bytes(p), got = column_bytes(q);
  ASSERT_EQ(got.size(), want.size());
  for (const auto& [name, bytes] : want) {
    ASSERT_EQ(got.count(name), 1u) << name;
    EXPECT_TRUE(got.at(name) == bytes) << "column " << name << " differs after the round trip";
  }
}

TEST_F(RestartTest, RunRecordRoundTrip) {
  // The run's record comes back with every array, empty ones and bytes outside ASCII included.
  ParticleStore p = filled_store(5, 2, comm.rank());
  gadfly::io::RunRecord run;
  run.reals["Times"] = {0.25, -1e300, 3.0 + comm.rank()};
  run.reals["Empty"] = {};
  run.integers["Ticks"] = {std::int64_t(1) << 62, -7};
  run.texts["Parameters"] = std::string("a\0b\xff\n", 5);
  write_restart_file(path, p, RestartOrigin{}, run);
  ParticleStore q;
  q.with_pm = q.with_rho_sync = q.with_velocity_gradient = true;
  gadfly::io::RunRecord back;
  read_restart_file(path, q, &back);
  EXPECT_EQ(back.reals, run.reals);
  EXPECT_EQ(back.integers, run.integers);
  EXPECT_EQ(back.texts, run.texts);
  EXPECT_EQ(back.real("Times", path)[2], 3.0 + comm.rank());
  EXPECT_CONTAINS(([&] {
                    try {
                      back.integer("Missing", path);
                    } catch (const InputError& e) {
                      return std::string(e.what());
                    }
                    return std::string();
                  })(),
                  "Run/Missing is missing");
}

TEST_F(RestartTest, AppendKeepsGasFirst) {
  // Restart files read on fewer ranks than wrote them: stores are appended, gas first.
  ParticleStore a = filled_store(7, 3, 1), b = filled_store(5, 2, 2);
  const auto ca = column_bytes(a), cb = column_bytes(b);
  a.append(b);
  ASSERT_EQ(a.size(), 12u);
  ASSERT_EQ(a.n_gas(), 5u);
  for (const auto& [name, bytes] : column_bytes(a)) {
    const std::vector<unsigned char>& x = ca.at(name);
    const std::vector<unsigned char>& y = cb.at(name);
    const bool gas_set = name.rfind("gas/", 0) == 0;
    const std::size_t row = x.size() / (gas_set ? 3 : 7);  // bytes per particle
    std::vector<unsigned char> want(x.begin(), x.begin() + 3 * row);
    want.insert(want.end(), y.begin(), y.begin() + 2 * row);
    if (!gas_set) {
      want.insert(want.end(), x.begin() + 3 * row, x.end());
      want.insert(want.end(), y.begin() + 2 * row, y.end());
    }
    EXPECT_TRUE(bytes == want) << name;
  }
}

TEST(RunState, EveryFieldIsVisited) {
  // Restart files save what RunState::for_each_field visits; every field is 8 bytes, so a field
  // added to the struct but not to the visitor fails here (as would a field of another size).
  gadfly::RunState s;
  std::size_t bytes = 0, fields = 0;
  s.for_each_field([&](const char*, auto& v) {
    static_assert(sizeof(v) == 8, "RunState holds 8-byte fields only");
    bytes += sizeof(v);
    ++fields;
  });
  EXPECT_EQ(bytes, sizeof(gadfly::RunState));
  EXPECT_GT(fields, 20u);
}

TEST_F(RestartTest, EveryColumnOfTheStoreIsIterated) {
  // The writer saves what for_each_column and for_each_gas_column visit. Every column is a
  // std::vector member; the store's other members (three flags) take less than one vector's
  // size, so the member count is sizeof / sizeof(vector). A column added to the store but not to
  // the iteration (and so never saved or exchanged) fails here.
  ParticleStore p;
  p.with_pm = p.with_rho_sync = p.with_velocity_gradient = true;
  std::size_t visited = 0;
  p.for_each_column([&](const char*, auto&) { ++visited; });
  p.for_each_gas_column([&](const char*, auto&) { ++visited; });
  // SPH builds hold MFM's five gradient columns empty and never visit them (particle_store.hpp).
  const std::size_t held_empty = gadfly::config::kHydro == gadfly::config::HydroKind::MFM ? 0 : 5;
  EXPECT_EQ(visited + held_empty, sizeof(ParticleStore) / sizeof(std::vector<double>));
}

TEST_F(RestartTest, ARewriteReplacesTheFileWhole) {
  ParticleStore a = filled_store(10, 4, 1), b = filled_store(12, 5, 2);
  write_restart_file(path, a, RestartOrigin{});
  write_restart_file(path, b, RestartOrigin{});
  ParticleStore q;
  q.with_pm = q.with_rho_sync = q.with_velocity_gradient = true;
  read_restart_file(path, q);
  EXPECT_EQ(q.size(), 12u);
  EXPECT_TRUE(column_bytes(q) == column_bytes(b));
}

TEST_F(RestartTest, DamagedAndForeignFilesAreRefusedByName) {
  ParticleStore p = filled_store(9, 3, 0);
  ParticleStore q;
  q.with_pm = q.with_rho_sync = q.with_velocity_gradient = true;

  EXPECT_CONTAINS(read_error(q), "does not exist");
  std::ofstream(path) << "not a restart file\n";
  EXPECT_CONTAINS(read_error(q), "is not an HDF5 file");

  write_restart_file(path, p, RestartOrigin{});
  edit_file([](hid_t f) { H5Adelete(f, "Complete"); });  // as if the writer died before the end
  EXPECT_CONTAINS(read_error(q), "is incomplete");
  EXPECT_CONTAINS(read_error(q), path);

  write_restart_file(path, p, RestartOrigin{});
  edit_file([](hid_t f) {
    const int v = gadfly::io::kRestartFormatVersion + 1;
    const hid_t a = H5Aopen(f, "FormatVersion", H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT, &v);
    H5Aclose(a);
  });
  EXPECT_CONTAINS(read_error(q), "format version");

  write_restart_file(path, p, RestartOrigin{});
  edit_file([](hid_t f) { H5Ldelete(f, "Particles/vel", H5P_DEFAULT); });
  EXPECT_CONTAINS(read_error(q), "column 'vel' is missing");

  write_restart_file(path, p, RestartOrigin{});
  ParticleStore no_pm;  // a run without TreePM holds no acc_pm / potential_pm
  no_pm.with_rho_sync = no_pm.with_velocity_gradient = true;
  EXPECT_CONTAINS(read_error(no_pm), "column sets");
  EXPECT_CONTAINS(read_error(no_pm), "with_pm=1");
}

TEST_F(RestartTest, AnUnwritableFolderIsAnOutputError) {
  ParticleStore p = filled_store(5, 2, 0);
  EXPECT_THROW(write_restart_file(dir + "/no/such/folder/restart.0.hdf5", p, RestartOrigin{}),
               gadfly::io::OutputError);
}

}  // namespace
