// IC reader: GADGET and SWIFT flavours, single and multi-file, names with and without .hdf5,
// box resolution and periodic wrapping, and every broken-IC case giving the same InputError on
// all ranks. IC files are made here with the HDF5 C API by rank 0.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <stdlib.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <set>

#include "gadfly/base/error.hpp"
#include "gadfly/io/hdf5_helpers.hpp"
#include "gadfly/io/ic_reader.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "ic_test_support.hpp"

namespace {

using ic_test::attr;
using ic_test::dataset;
using ic_test::uniform;

// How to make one IC file.
struct IcSpec {
  Counts counts{4, 6, 0, 0, 2, 0};  // NumPart_ThisFile
  std::optional<Counts> totals;     // NumPart_Total (default: counts)
  int num_files = 1;
  std::uint64_t first_id = 1;  // IDs first_id, first_id + 1, ... in file order
  std::vector<double> box{10.0};
  bool swift = false;  // 7-element arrays, BoxSize [3], uint64 IDs, Masses always
  std::uint64_t type6 = 0;
  bool masses = true;
  std::array<double, 6> mass_table{};
  std::string high_word = "NumPart_Total_HighWord";
  bool hsml = true;
  int entropy = 0;
  double coord_scale = 1.0;  // coordinates in [0, scale * box)
};

void write_ic(const std::string& path, const IcSpec& spec,
              const std::function<void(hid_t)>& mutate = {}) {
  H5Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  ASSERT_TRUE(f.valid());
  {
    H5Handle h(H5Gcreate2(f.get(), "Header", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    const hsize_t nt = spec.swift ? 7 : 6;
    const Counts tot = spec.totals ? *spec.totals : spec.counts;
    std::vector<std::uint64_t> this_file(spec.counts.begin(), spec.counts.end());
    std::vector<std::uint32_t> low(nt), high(nt, 0), flag(nt, 0);
    for (int t = 0; t < 6; ++t) low[t] = static_cast<std::uint32_t>(tot[t]);
    if (spec.swift) {
      this_file.push_back(spec.type6);
      low[6] = static_cast<std::uint32_t>(spec.type6);
    }
    flag[0] = static_cast<std::uint32_t>(spec.entropy);
    if (spec.swift) {
      attr(h.get(), "NumPart_ThisFile", H5T_STD_I64LE, H5T_NATIVE_UINT64, this_file.data(), nt);
    } else {
      std::vector<std::int32_t> tf(this_file.begin(), this_file.end());
      attr(h.get(), "NumPart_ThisFile", H5T_STD_I32LE, H5T_NATIVE_INT32, tf.data(), nt);
    }
    attr(h.get(), "NumPart_Total", H5T_STD_U32LE, H5T_NATIVE_UINT32, low.data(), nt);
    attr(h.get(), spec.high_word.c_str(), H5T_STD_U32LE, H5T_NATIVE_UINT32, high.data(), nt);
    std::vector<double> mt(spec.mass_table.begin(), spec.mass_table.end());
    if (spec.swift) mt.push_back(0);
    attr(h.get(), "MassTable", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, mt.data(), nt);
    attr(h.get(), "Flag_Entropy_ICs", H5T_STD_U32LE, H5T_NATIVE_UINT32, flag.data(), nt);
    const double time = 0.02, z = 49;
    attr(h.get(), "Time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &time, 1, !spec.swift);
    attr(h.get(), "Redshift", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &z, 1, !spec.swift);
    if (!spec.box.empty())
      attr(h.get(), "BoxSize", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, spec.box.data(), spec.box.size(),
           spec.box.size() == 1 && !spec.swift);
    attr(h.get(), "NumFilesPerSnapshot", H5T_STD_I32LE, H5T_NATIVE_INT, &spec.num_files, 1,
         !spec.swift);
  }
  std::uint64_t id = spec.first_id;
  const double box0 = spec.box.empty() ? 1.0 : spec.box[0];
  for (int t = 0; t < (spec.swift ? 7 : 6); ++t) {
    const std::uint64_t n = t < 6 ? spec.counts[t] : spec.type6;
    if (n == 0) continue;
    const std::string g = "PartType" + std::to_string(t);
    H5Handle grp(H5Gcreate2(f.get(), g.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    std::vector<double> pos(3 * n), vel(3 * n), mass(n), u(n), hsml(n, 0.5);
    std::vector<std::uint64_t> ids(n);
    for (std::uint64_t i = 0; i < n; ++i) {
      ids[i] = id++;
      for (int d = 0; d < 3; ++d) {
        pos[3 * i + d] = spec.coord_scale * box0 * uniform(3 * ids[i] + d);
        vel[3 * i + d] = uniform(7 * ids[i] + d) - 0.5;
      }
      mass[i] = 1.0 + uniform(11 * ids[i]);
      u[i] = uniform(13 * ids[i]);
    }
    dataset(grp.get(), "Coordinates", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pos.data(), {n, 3});
    // GADGET files often hold float32 velocities and uint32 IDs: the reader converts.
    dataset(grp.get(), "Velocities", spec.swift ? H5T_IEEE_F64LE : H5T_IEEE_F32LE,
            H5T_NATIVE_DOUBLE, vel.data(), {n, 3});
    dataset(grp.get(), "ParticleIDs", spec.swift ? H5T_STD_U64LE : H5T_STD_U32LE, H5T_NATIVE_UINT64,
            ids.data(), {n});
    if (spec.masses || spec.swift)
      dataset(grp.get(), "Masses", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, mass.data(), {n});
    if (t == 0) {
      dataset(grp.get(), "InternalEnergy", H5T_IEEE_F32LE, H5T_NATIVE_DOUBLE, u.data(), {n});
      if (spec.hsml)
        dataset(grp.get(), "SmoothingLength", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, hsml.data(), {n});
    }
  }
  if (mutate) mutate(f.get());
}

// Overwrite one element of a dataset (the value is converted to the file type).
void poke(hid_t file, const std::string& name, hsize_t row, hsize_t comp, double value) {
  H5Handle d(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  H5Handle fs_(H5Dget_space(d.get()), H5Sclose);
  const int nd = H5Sget_simple_extent_ndims(fs_.get());
  hsize_t start[2] = {row, comp}, count[2] = {1, 1};
  H5Sselect_hyperslab(fs_.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  hsize_t one = 1;
  H5Handle ms(H5Screate_simple(1, &one, nullptr), H5Sclose);
  (void)nd;
  H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, ms.get(), fs_.get(), H5P_DEFAULT, &value);
}

void replace_attr_u32(hid_t file, const char* name, std::vector<std::uint32_t> v) {
  H5Handle h(H5Gopen2(file, "Header", H5P_DEFAULT), H5Gclose);
  H5Adelete(h.get(), name);
  attr(h.get(), name, H5T_STD_U32LE, H5T_NATIVE_UINT32, v.data(), v.size());
}

class IcTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (comm.is_root()) {
      char tmpl[] = "/tmp/gadfly_ic_XXXXXX";
      dir = mkdtemp(tmpl);
    }
    comm.broadcast(dir);
  }
  void TearDown() override {
    // Every HDF5 handle of the reader/writer (and of the test) must be closed again.
    EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
    comm.barrier();
    if (comm.is_root()) fs::remove_all(dir);
  }
  // Rank 0 writes the file; everybody waits for it.
  void make(const std::string& name, const IcSpec& spec,
            const std::function<void(hid_t)>& mutate = {}) {
    if (comm.is_root()) write_ic(dir + "/" + name, spec, mutate);
    comm.barrier();
  }
  // Read and return the InputError message, checking that every rank got the same one.
  std::string read_error(const std::string& name, IcReadOptions opts = {}) {
    ParticleStore p;
    std::string message;
    try {
      gadfly::io::read_initial_conditions(comm, dir + "/" + name, opts, p);
      message = "no error";
    } catch (const InputError& e) {
      message = e.what();
    }
    std::string root = message;
    comm.broadcast(root);
    EXPECT_EQ(message, root) << "rank " << comm.rank() << " disagrees with rank 0";
    if (comm.is_root() && std::getenv("GADFLY_TEST_VERBOSE") != nullptr)
      std::printf("InputError: %s\n", message.c_str());
    return message;
  }
  IcData read(const std::string& name, ParticleStore& p, IcReadOptions opts = {}) {
    return gadfly::io::read_initial_conditions(comm, dir + "/" + name, opts, p);
  }
  Communicator comm;
  std::string dir;
};

std::set<std::uint64_t> all_ids(const Communicator& comm, const ParticleStore& p) {
  std::vector<std::uint64_t> ids = comm.allgatherv(p.id);
  return std::set<std::uint64_t>(ids.begin(), ids.end());
}

}  // namespace

// ---- files that must be read ----------------------------------------------------------------

TEST_F(IcTest, GadgetSingleFileWithAndWithoutSuffix) {
  IcSpec spec;
  make("ics.hdf5", spec);
  for (const char* name : {"ics", "ics.hdf5"}) {
    ParticleStore p;
    IcData d = read(name, p);
    EXPECT_EQ(d.header.flavour, "GADGET");
    EXPECT_EQ(d.header.num_total, (Counts{4, 6, 0, 0, 2, 0}));
    EXPECT_EQ(d.header.redshift, 49.0);
    EXPECT_TRUE(d.has_smoothing_length);
    EXPECT_EQ(d.files, std::vector<std::string>{dir + "/ics.hdf5"});
    ASSERT_TRUE(d.header.box_sides.has_value());
    EXPECT_EQ(d.box.len, (Vec3{10, 10, 10}));
    EXPECT_TRUE(d.box.periodic[0] && d.box.periodic[1] && d.box.periodic[2]);
    // Balanced contiguous shares per type, gas first.
    const auto counts = p.count_by_type();
    const std::uint64_t r = comm.rank(), n = comm.size();
    for (int t = 0; t < 6; ++t)
      EXPECT_EQ(counts[t], d.header.num_total[t] * (r + 1) / n - d.header.num_total[t] * r / n);
    EXPECT_EQ(p.n_gas(), counts[0]);
    for (std::size_t i = 0; i < p.size(); ++i) {
      EXPECT_EQ(p.type[i] == 0, i < p.n_gas());
      EXPECT_GT(p.mass[i], 0.0);
      if (i > 0) {
        EXPECT_GT(p.id[i], p.id[i - 1]);  // file order kept
      }
    }
    EXPECT_EQ(all_ids(comm, p).size(), 12u);
  }
}

TEST_F(IcTest, MassesFromMassTableAndHighWordAlias) {
  IcSpec spec;
  spec.masses = false;
  spec.mass_table = {0.5, 0.25, 0, 0, 2.0, 0};
  spec.high_word = "NumPart_Total_HW";
  spec.hsml = false;
  spec.entropy = 1;
  make("ics.hdf5", spec);
  ParticleStore p;
  IcData d = read("ics", p);
  EXPECT_FALSE(d.has_smoothing_length);
  EXPECT_TRUE(d.header.entropy_ics);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p.mass[i], spec.mass_table[p.type[i]]);
}

TEST_F(IcTest, SwiftFlavourWithBoxVectorSevenTypesAndMasses) {
  IcSpec spec;
  spec.swift = true;
  spec.box = {10.0, 5.0, 2.5};
  spec.type6 = 3;  // ignored with a warning
  make("swift.hdf5", spec);
  ParticleStore p;
  IcData d = read("swift", p);
  EXPECT_EQ(d.header.flavour, "SWIFT");
  EXPECT_EQ(d.header.ignored_type6, 3u);
  EXPECT_EQ(d.header.num_total, (Counts{4, 6, 0, 0, 2, 0}));
  EXPECT_EQ(d.box.len, (Vec3{10.0, 5.0, 2.5}));
  EXPECT_EQ(comm.sum<unsigned long long>(p.size()), 12u);
  for (const auto& x : p.pos) {
    EXPECT_LT(x[1], 5.0);
    EXPECT_LT(x[2], 2.5);
  }
}

TEST_F(IcTest, MultiFileSetIsDiscoveredFromTheBaseName) {
  const Counts total{5, 7, 0, 1, 0, 2};
  const std::vector<Counts> per_file{{2, 3, 0, 0, 0, 1}, {0, 4, 0, 1, 0, 0}, {3, 0, 0, 0, 0, 1}};
  std::uint64_t id = 1;
  for (int k = 0; k < 3; ++k) {
    IcSpec spec;
    spec.counts = per_file[k];
    spec.totals = total;
    spec.num_files = 3;
    spec.first_id = id;
    for (auto c : per_file[k]) id += c;
    make("multi." + std::to_string(k) + ".hdf5", spec);
  }
  for (const char* name : {"multi", "multi.0.hdf5"}) {
    ParticleStore p;
    IcData d = read(name, p);
    EXPECT_EQ(d.header.num_files, 3);
    EXPECT_EQ(d.files.size(), 3u);
    EXPECT_EQ(d.header.num_total, total);
    std::set<std::uint64_t> ids = all_ids(comm, p);
    EXPECT_EQ(ids.size(), 15u);
    EXPECT_EQ(*ids.begin(), 1u);
    EXPECT_EQ(*ids.rbegin(), 15u);
    EXPECT_EQ(comm.sum<unsigned long long>(p.count_by_type()[5]), 2u);
  }
}

TEST_F(IcTest, CoordinatesOutsideThePeriodicBoxAreWrappedAndCounted) {
  IcSpec spec;
  make("ics.hdf5", spec, [](hid_t f) {
    poke(f, "PartType0/Coordinates", 0, 0, -0.5);    // -> 9.5
    poke(f, "PartType0/Coordinates", 0, 1, 25.0);    // same particle, counted once -> 5
    poke(f, "PartType1/Coordinates", 3, 2, 10.0);    // exactly L -> 0
    poke(f, "PartType4/Coordinates", 1, 0, -1e-17);  // rounds to L -> 0
  });
  ParticleStore p;
  IcData d = read("ics", p);
  EXPECT_EQ(d.wrapped_count, 3u);
  for (const auto& x : p.pos)
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(x[k], 0.0);
      EXPECT_LT(x[k], 10.0);
    }
  std::vector<Vec3> all = comm.allgatherv(p.pos);
  EXPECT_EQ(all[0][0], 9.5);
  EXPECT_EQ(all[0][1], 5.0);
}

TEST_F(IcTest, BoxResolution) {
  IcSpec spec;
  spec.box = {};
  make("nobox.hdf5", spec);
  ParticleStore p;
  IcData d = read("nobox", p);
  EXPECT_FALSE(d.box.any_periodic());
  EXPECT_EQ(d.box.max_side(), 0.0);
  EXPECT_EQ(d.wrapped_count, 0u);
  IcReadOptions opts;
  opts.box_size = {20.0, 10.0, 10.0};
  d = read("nobox", p, opts);
  EXPECT_EQ(d.box.len, (Vec3{20.0, 10.0, 10.0}));
  make("box.hdf5", IcSpec{});            // Header/BoxSize = 10
  opts.box_size = {10.0 * (1 + 1e-12)};  // agrees to 1e-10
  d = read("box", p, opts);
  EXPECT_EQ(d.box.len[0], 10.0 * (1 + 1e-12));  // the parameter file wins
  // BoxSize 0 in the parameter file means open boundaries, as 0 in the IC header (issue 11).
  opts.box_size = {0.0};
  d = read("nobox", p, opts);
  EXPECT_FALSE(d.box.any_periodic());
  const std::string e = read_error("box", opts);  // ...and contradicts periodic ICs
  EXPECT_CONTAINS(e, "parameter file gives BoxSize = 0 (open boundaries)");
}

// ---- broken files: one clear InputError, identical on every rank ------------------------------

TEST_F(IcTest, MissingFileNamesEveryCandidate) {
  std::string e = read_error("nothere");
  EXPECT_CONTAINS(e, "IC file not found");
  EXPECT_CONTAINS(e, dir + "/nothere.hdf5");
  EXPECT_CONTAINS(e, dir + "/nothere.0.hdf5");
}

TEST_F(IcTest, TextFileIsNotHdf5) {
  if (comm.is_root()) std::ofstream(dir + "/text.hdf5") << "this is not an HDF5 file\n";
  comm.barrier();
  std::string e = read_error("text");
  EXPECT_CONTAINS(e, dir + "/text.hdf5");
  EXPECT_CONTAINS(e, "not an HDF5 file");
}

TEST_F(IcTest, TruncatedFileIsReported) {
  IcSpec spec;
  spec.counts = {400, 400, 0, 0, 0, 0};
  make("cut.hdf5", spec);
  if (comm.is_root()) fs::resize_file(dir + "/cut.hdf5", fs::file_size(dir + "/cut.hdf5") / 2);
  comm.barrier();
  std::string e = read_error("cut");
  EXPECT_CONTAINS(e, dir + "/cut.hdf5");
  EXPECT_CONTAINS(e, "truncated or corrupt");
}

TEST_F(IcTest, MissingHeader) {
  IcSpec spec;
  make("ics.hdf5", spec, [](hid_t f) { H5Ldelete(f, "Header", H5P_DEFAULT); });
  EXPECT_CONTAINS(read_error("ics"), "no Header group");
}

TEST_F(IcTest, MissingDatasetAndGroup) {
  make("a.hdf5", IcSpec{}, [](hid_t f) { H5Ldelete(f, "PartType1/Velocities", H5P_DEFAULT); });
  std::string e = read_error("a");
  EXPECT_CONTAINS(e, dir + "/a.hdf5");
  EXPECT_CONTAINS(e, "PartType1/Velocities is missing");
  make("b.hdf5", IcSpec{}, [](hid_t f) { H5Ldelete(f, "PartType4", H5P_DEFAULT); });
  EXPECT_CONTAINS(read_error("b"), "group PartType4 is missing");
  make("c.hdf5", IcSpec{}, [](hid_t f) { H5Ldelete(f, "PartType0/InternalEnergy", H5P_DEFAULT); });
  EXPECT_CONTAINS(read_error("c"), "PartType0/InternalEnergy is missing");
  IcSpec nomass;
  nomass.masses = false;  // and MassTable zero
  make("d.hdf5", nomass);
  EXPECT_CONTAINS(read_error("d"), "Masses is missing and Header/MassTable");
}

TEST_F(IcTest, WrongShapes) {
  make("a.hdf5", IcSpec{}, [](hid_t f) {
    H5Ldelete(f, "PartType1/Coordinates", H5P_DEFAULT);
    std::vector<double> v(12, 1.0);
    H5Handle g(H5Gopen2(f, "PartType1", H5P_DEFAULT), H5Gclose);
    dataset(g.get(), "Coordinates", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), {6, 2});
  });
  std::string e = read_error("a");
  EXPECT_CONTAINS(e, "PartType1/Coordinates has shape (6, 2); expected (6, 3)");
  make("b.hdf5", IcSpec{}, [](hid_t f) {
    H5Ldelete(f, "PartType0/Masses", H5P_DEFAULT);
    std::vector<double> v(3, 1.0);
    H5Handle g(H5Gopen2(f, "PartType0", H5P_DEFAULT), H5Gclose);
    dataset(g.get(), "Masses", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), {3});
  });
  EXPECT_CONTAINS(read_error("b"), "PartType0/Masses has shape (3,); expected (4,)");
  make("c.hdf5", IcSpec{}, [](hid_t f) {
    H5Handle h(H5Gopen2(f, "Header", H5P_DEFAULT), H5Gclose);
    H5Adelete(h.get(), "MassTable");
    std::vector<double> v(5, 0.0);
    attr(h.get(), "MassTable", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), 5);
  });
  EXPECT_CONTAINS(read_error("c"), "Header/MassTable has 5 elements; expected 6 (GADGET) or 7");
}

TEST_F(IcTest, HeaderCountsThatDisagree) {
  // NumPart_Total says 5 gas, the only file holds 4.
  make("a.hdf5", IcSpec{}, [](hid_t f) {
    replace_attr_u32(f, "NumPart_Total", {5, 6, 0, 0, 2, 0});
  });
  std::string e = read_error("a");
  EXPECT_CONTAINS(e, "Header/NumPart_Total[0] = 5 but the sum of NumPart_ThisFile[0] over 1 file");
  // Multi-file: the files hold one type-1 particle fewer than the total.
  for (int k = 0; k < 2; ++k) {
    IcSpec spec;
    spec.counts = {2, 3, 0, 0, 0, 0};
    spec.totals = Counts{4, 7, 0, 0, 0, 0};
    spec.num_files = 2;
    spec.first_id = 1 + 5 * k;
    make("m." + std::to_string(k) + ".hdf5", spec);
  }
  e = read_error("m");
  EXPECT_CONTAINS(e, "NumPart_Total[1] = 7 but the sum of NumPart_ThisFile[1] over 2 file(s) is 6");
  // A file of the set disagrees with file 0 about the total.
  for (int k = 0; k < 2; ++k) {
    IcSpec spec;
    spec.counts = {2, 3, 0, 0, 0, 0};
    spec.totals = k == 0 ? Counts{4, 6, 0, 0, 0, 0} : Counts{4, 9, 0, 0, 0, 0};
    spec.num_files = 2;
    spec.first_id = 1 + 5 * k;
    make("n." + std::to_string(k) + ".hdf5", spec);
  }
  e = read_error("n");
  EXPECT_CONTAINS(e, dir + "/n.1.hdf5");
  EXPECT_CONTAINS(e, "NumPart_Total[1] = 9 disagrees with 6");
  // A missing file of the set.
  IcSpec spec;
  spec.num_files = 2;
  make("p.0.hdf5", spec);
  EXPECT_CONTAINS(read_error("p"), dir + "/p.1.hdf5' not found");
}

TEST_F(IcTest, NonFiniteValuesNameDatasetRowAndId) {
  make("a.hdf5", IcSpec{}, [](hid_t f) {
    poke(f, "PartType1/Velocities", 2, 1, std::numeric_limits<double>::quiet_NaN());
  });
  std::string e = read_error("a");
  EXPECT_CONTAINS(e, "PartType1/Velocities row 2 (ParticleID 7) holds nan; expected finite");
  make("b.hdf5", IcSpec{}, [](hid_t f) {
    poke(f, "PartType0/InternalEnergy", 3, 0, std::numeric_limits<double>::infinity());
  });
  EXPECT_CONTAINS(read_error("b"), "PartType0/InternalEnergy row 3 (ParticleID 4) holds inf");
  make("c.hdf5", IcSpec{}, [](hid_t f) {
    poke(f, "PartType4/Coordinates", 1, 2, -std::numeric_limits<double>::infinity());
  });
  EXPECT_CONTAINS(read_error("c"), "PartType4/Coordinates row 1 (ParticleID 12) holds -inf");
}

TEST_F(IcTest, BadMassesEnergiesAndIds) {
  make("a.hdf5", IcSpec{}, [](hid_t f) { poke(f, "PartType1/Masses", 5, 0, -1.0); });
  EXPECT_CONTAINS(read_error("a"),
                  "PartType1/Masses row 5 (ParticleID 10) holds -1; expected a mass > 0");
  make("b.hdf5", IcSpec{}, [](hid_t f) { poke(f, "PartType4/Masses", 0, 0, 0.0); });
  EXPECT_CONTAINS(read_error("b"), "holds 0; expected a mass > 0");
  make("c.hdf5", IcSpec{}, [](hid_t f) { poke(f, "PartType0/InternalEnergy", 1, 0, -2.0); });
  EXPECT_CONTAINS(
      read_error("c"),
      "PartType0/InternalEnergy row 1 (ParticleID 2) holds -2; expected an internal energy >= 0");
  make("d.hdf5", IcSpec{}, [](hid_t f) {
    H5Ldelete(f, "PartType1/ParticleIDs", H5P_DEFAULT);
    std::vector<long long> ids{5, 6, -7, 8, 9, 10};
    H5Handle g(H5Gopen2(f, "PartType1", H5P_DEFAULT), H5Gclose);
    dataset(g.get(), "ParticleIDs", H5T_STD_I64LE, H5T_NATIVE_LLONG, ids.data(), {6});
  });
  EXPECT_CONTAINS(read_error("d"), "PartType1/ParticleIDs row 2 holds -7; expected a value >= 0");
}

TEST_F(IcTest, DuplicateIdsAcrossTypesAndFilesAreFoundGlobally) {
  make("a.hdf5", IcSpec{}, [](hid_t f) { poke(f, "PartType4/ParticleIDs", 1, 0, 3.0); });
  std::string e = read_error("a");
  EXPECT_CONTAINS(e, "duplicate ParticleIDs: ID 3 occurs 2 times");
  EXPECT_CONTAINS(e, "PartType0 row 2 of '" + dir + "/a.hdf5'");
  EXPECT_CONTAINS(e, "PartType4 row 1 of '" + dir + "/a.hdf5'");
  // Two files whose ID ranges overlap by three IDs: the smallest duplicate is reported.
  for (int k = 0; k < 2; ++k) {
    IcSpec spec;
    spec.counts = {2, 3, 0, 0, 0, 0};
    spec.totals = Counts{4, 6, 0, 0, 0, 0};
    spec.num_files = 2;
    spec.first_id = 1 + 2 * k;
    make("m." + std::to_string(k) + ".hdf5", spec);
  }
  e = read_error("m");
  EXPECT_CONTAINS(e, "ID 3 occurs 2 times");
  EXPECT_CONTAINS(e, "m.1.hdf5");
}

TEST_F(IcTest, ZeroParticlesAndBadHeaderArrays) {
  IcSpec spec;
  spec.counts = {0, 0, 0, 0, 0, 0};
  make("empty.hdf5", spec);
  EXPECT_CONTAINS(read_error("empty"), "holds no particles");
  make("short.hdf5", IcSpec{}, [](hid_t f) {
    replace_attr_u32(f, "NumPart_Total", {4, 6, 0, 0, 2});
    replace_attr_u32(f, "NumPart_Total_HighWord", {0, 0, 0, 0, 0});
  });
  EXPECT_CONTAINS(read_error("short"),
                  "Header/NumPart_Total has 5 elements; expected 6 (GADGET) or 7 (SWIFT)");
  IcSpec multi;
  multi.num_files = 2;
  make("single.hdf5", multi);
  EXPECT_CONTAINS(read_error("single"), "must be named <base>.0.hdf5");
}

TEST_F(IcTest, BoxDisagreementNamesBothValuesAndSources) {
  make("ics.hdf5", IcSpec{});
  IcReadOptions opts;
  opts.box_size = {12.5};
  std::string e = read_error("ics", opts);
  EXPECT_CONTAINS(e, "BoxSize disagreement");
  EXPECT_CONTAINS(e, "parameter file gives BoxSize = 12.5");
  EXPECT_CONTAINS(e, "'" + dir + "/ics.hdf5' Header/BoxSize = 10");
  IcSpec swift;
  swift.swift = true;
  swift.box = {10.0, 5.0, 2.5};
  make("swift.hdf5", swift);
  opts.box_size = {10.0, 5.0, 3.0};
  e = read_error("swift", opts);
  EXPECT_CONTAINS(e, "BoxSize = [10, 5, 3]");
  EXPECT_CONTAINS(e, "Header/BoxSize = [10, 5, 2.5]");
  opts.box_size = {1.0, 2.0};
  EXPECT_CONTAINS(read_error("swift", opts), "BoxSize in the parameter file has 2 values");
}

TEST_F(IcTest, FewerParticlesThanRanksLeavesSomeRanksEmpty) {
  IcSpec spec;
  spec.counts = {0, 0, 0, 0, 0, 2};
  make("two.hdf5", spec);
  ParticleStore p;
  IcData d = read("two", p);
  EXPECT_EQ(d.header.num_total[5], 2u);
  EXPECT_EQ(comm.sum<unsigned long long>(p.size()), 2u);
  EXPECT_EQ(p.n_gas(), 0u);
  EXPECT_FALSE(d.has_smoothing_length);  // no gas at all
  EXPECT_EQ(all_ids(comm, p), (std::set<std::uint64_t>{1, 2}));
}
