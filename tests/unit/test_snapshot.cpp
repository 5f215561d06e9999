// Snapshot writer: bitwise round trips (single and multi-file) independent of the rank count,
// the GADGET profile of formats.md 1.9 checked through the HDF5 C API, and temp-name atomicity.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <stdlib.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "expect_contains.hpp"
#include "gadfly/base/error.hpp"
#include "gadfly/io/hdf5_helpers.hpp"
#include "gadfly/io/ic_reader.hpp"
#include "gadfly/io/snapshot_writer.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/particles/field_registry.hpp"

namespace fs = std::filesystem;
using gadfly::Vec3;
using gadfly::io::Attribute;
using gadfly::io::SnapshotSpec;
using gadfly::io::h5::H5Handle;
using gadfly::mpi::Communicator;
using gadfly::particles::FieldInfo;
using gadfly::particles::ParticleStore;

namespace {

constexpr std::array<std::uint64_t, 6> kCounts = {7, 11, 0, 0, 3, 1};

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
double uniform(std::uint64_t seed) {
  return (mix(seed) >> 11) * 0x1.0p-53;
}

std::uint64_t type_offset(int t) {
  std::uint64_t o = 0;
  for (int s = 0; s < t; ++s) o += kCounts[s];
  return o;
}

// The global particle set in type order (gas first), with values that use all 53 mantissa bits.
ParticleStore global_store() {
  ParticleStore g;
  std::uint64_t n = 0;
  for (auto c : kCounts) n += c;
  g.resize(n, kCounts[0]);
  for (std::size_t i = 0; i < n; ++i) {
    int t = 0;
    while (i >= type_offset(t + 1)) ++t;
    g.type[i] = static_cast<std::int8_t>(t);
    g.id[i] = 1000 + 7 * i;
    g.mass[i] = t == 1 ? 0.25 : 1.0 + uniform(10 * i);  // type 1 has one mass: MassTable
    for (int d = 0; d < 3; ++d) {
      g.pos[i][d] = 10.0 * uniform(100 * i + d);
      g.vel[i][d] = uniform(200 * i + d) - 0.5;
    }
  }
  for (std::size_t i = 0; i < g.n_gas(); ++i) {
    g.u[i] = uniform(300 * i);
    g.hsml[i] = 0.1 + uniform(400 * i);
    g.rho[i] = uniform(500 * i);
    g.div_v[i] = uniform(600 * i) - 0.5;
    g.num_ngb[i] = 32 + uniform(700 * i);
    for (int d = 0; d < 3; ++d) g.curl_v[i][d] = uniform(800 * i + d);
  }
  return g;
}

// Copy rows sel of g into a new store (registry columns and type).
ParticleStore extract(ParticleStore& g, const std::vector<std::size_t>& sel, std::size_t n_gas) {
  ParticleStore p;
  p.resize(sel.size(), n_gas);
  for (std::size_t j = 0; j < sel.size(); ++j) p.type[j] = g.type[sel[j]];
  for (const FieldInfo& f : gadfly::particles::field_registry()) {
    auto src = f.column(g), dst = f.column(p);
    const std::size_t row = gadfly::io::h5::element_size(src.element) * src.components;
    const std::size_t rows = f.gas_only ? n_gas : sel.size();
    for (std::size_t j = 0; j < rows; ++j)
      std::memcpy(static_cast<char*>(dst.data) + j * row,
                  static_cast<const char*>(src.data) + sel[j] * row, row);
  }
  return p;
}

// This rank's part of the global set: an uneven contiguous chunk of each type (rank 0 gets
// nothing when P > 1), with the non-gas types interleaved so the writer must sort by type.
ParticleStore local_store(const Communicator& comm, ParticleStore& g) {
  const std::uint64_t p = comm.size(), r = comm.rank();
  auto bound = [&](std::uint64_t n, std::uint64_t q) {
    return n * (q * (q + 1) / 2) / (p * (p + 1) / 2);
  };
  std::vector<std::vector<std::size_t>> per_type(6);
  for (int t = 0; t < 6; ++t)
    for (std::uint64_t k = bound(kCounts[t], r); k < bound(kCounts[t], r + 1); ++k)
      per_type[t].push_back(type_offset(t) + k);
  std::vector<std::size_t> sel = per_type[0];
  bool more = true;
  for (std::size_t k = 0; more; ++k) {
    more = false;
    for (int t = 5; t >= 1; --t)
      if (k < per_type[t].size()) {
        sel.push_back(per_type[t][k]);
        more = true;
      }
  }
  return extract(g, sel, per_type[0].size());
}

SnapshotSpec make_spec(const std::string& dir, int num_files) {
  SnapshotSpec s;
  s.output_dir = dir;
  s.base = "snap";
  s.number = 7;
  s.num_files = num_files;
  s.time = 0.125;
  s.redshift = 0;
  s.box = gadfly::Box::periodic_box(Vec3{10.0, 10.0, 10.0}, 3);
  s.omega0 = 0.3;
  s.omega_lambda = 0.7;
  s.omega_baryon = 0.04;
  s.hubble_param = 0.7;
  s.parameters = {{"InitCondFile", std::string("ics/box")},
                  {"MaxSizeTimestep", 0.01},
                  {"NumFilesPerSnapshot", static_cast<long long>(num_files)},
                  {"BoxSize", 10.0},
                  {"Softenings", std::vector<double>{0.1, 0.2}},
                  {"EmptyString", std::string()}};
  s.config = gadfly::io::build_config_attributes();
  return s;
}

// A temporary directory shared by all ranks, removed at the end of the test.
class SnapshotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (comm.is_root()) {
      char tmpl[] = "/tmp/gadfly_snap_XXXXXX";
      dir = mkdtemp(tmpl);
    }
    comm.broadcast(dir);
  }
  void TearDown() override {
    // Every HDF5 handle of the reader/writer (and of the test) must be closed again.
    EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
    comm.barrier();
    // GADFLY_KEEP_TEST_FILES=1 keeps the snapshots for inspection with h5py/yt/pynbody.
    if (comm.is_root() && std::getenv("GADFLY_KEEP_TEST_FILES") != nullptr)
      std::printf("kept %s\n", dir.c_str());
    else if (comm.is_root())
      fs::remove_all(dir);
  }
  Communicator comm;
  std::string dir;
};

// Every dataset of every file equals the global set, byte for byte.
void expect_files_match(const SnapshotSpec& spec, ParticleStore& g) {
  std::array<std::uint64_t, 6> row_in_type{};
  for (int k = 0; k < spec.num_files; ++k) {
    H5Handle f(H5Fopen(gadfly::io::snapshot_path(spec, k).c_str(), H5F_ACC_RDONLY, H5P_DEFAULT),
               H5Fclose);
    ASSERT_TRUE(f.valid()) << gadfly::io::snapshot_path(spec, k);
    std::vector<std::uint64_t> this_file(6);
    H5Handle hdr(H5Gopen2(f.get(), "Header", H5P_DEFAULT), H5Gclose);
    H5Handle a(H5Aopen(hdr.get(), "NumPart_ThisFile", H5P_DEFAULT), H5Aclose);
    H5Aread(a.get(), H5T_NATIVE_UINT64, this_file.data());
    for (int t = 0; t < 6; ++t) {
      const std::string group = "PartType" + std::to_string(t);
      EXPECT_EQ(H5Lexists(f.get(), group.c_str(), H5P_DEFAULT) > 0, this_file[t] > 0) << group;
      if (this_file[t] == 0) continue;
      for (const FieldInfo& fi : gadfly::particles::field_registry()) {
        if (!fi.in_snapshot || (fi.gas_only && t != 0)) continue;
        auto col = fi.column(g);
        const std::size_t row = gadfly::io::h5::element_size(col.element) * col.components;
        std::vector<char> bytes(this_file[t] * row);
        H5Handle d(H5Dopen2(f.get(), (group + "/" + fi.name).c_str(), H5P_DEFAULT), H5Dclose);
        H5Dread(d.get(), gadfly::io::h5::native_type(col.element), H5S_ALL, H5S_ALL, H5P_DEFAULT,
                bytes.data());
        const char* expected =
            static_cast<const char*>(col.data) + (type_offset(t) + row_in_type[t]) * row;
        EXPECT_EQ(std::memcmp(bytes.data(), expected, bytes.size()), 0)
            << "file " << k << " " << group << "/" << fi.name;
      }
      row_in_type[t] += this_file[t];
    }
  }
  for (int t = 0; t < 6; ++t) EXPECT_EQ(row_in_type[t], kCounts[t]);
}

// Read the snapshot back as ICs: each rank's balanced share equals the global set bitwise.
void expect_reads_back(const Communicator& comm, const std::string& name, ParticleStore& g,
                       int num_files) {
  ParticleStore in;
  gadfly::io::IcReadOptions opts;
  gadfly::io::IcData data = gadfly::io::read_initial_conditions(comm, name, opts, in);
  EXPECT_EQ(data.header.num_files, num_files);
  EXPECT_EQ(data.header.flavour, "GADGET");
  EXPECT_EQ(data.header.time, 0.125);
  EXPECT_TRUE(data.has_smoothing_length);
  EXPECT_EQ(data.wrapped_count, 0u);
  ASSERT_TRUE(data.header.box_sides.has_value());
  EXPECT_EQ(*data.header.box_sides, (Vec3{10.0, 10.0, 10.0}));
  for (int t = 0; t < 6; ++t) EXPECT_EQ(data.header.num_total[t], kCounts[t]);
  EXPECT_EQ(data.header.mass_table[1], 0.25);
  EXPECT_EQ(data.header.mass_table[0], 0.0);
  std::size_t j = 0;
  for (int t = 0; t < 6; ++t) {
    const std::uint64_t lo = kCounts[t] * comm.rank() / comm.size();
    const std::uint64_t hi = kCounts[t] * (comm.rank() + 1) / comm.size();
    for (std::uint64_t k = lo; k < hi; ++k, ++j) {
      const std::size_t i = type_offset(t) + k;
      ASSERT_LT(j, in.size());
      EXPECT_EQ(in.type[j], t);
      EXPECT_EQ(in.id[j], g.id[i]);
      EXPECT_EQ(in.mass[j], g.mass[i]);
      EXPECT_EQ(std::memcmp(in.pos[j].data(), g.pos[i].data(), sizeof(Vec3)), 0);
      EXPECT_EQ(std::memcmp(in.vel[j].data(), g.vel[i].data(), sizeof(Vec3)), 0);
      if (t == 0) {
        EXPECT_EQ(in.u[j], g.u[i]);
        EXPECT_EQ(in.hsml[j], g.hsml[i]);
      }
    }
  }
  EXPECT_EQ(j, in.size());
}

}  // namespace

TEST_F(SnapshotTest, SingleFileRoundTripIsBitwiseWhateverTheRankCount) {
  ParticleStore g = global_store();
  ParticleStore local = local_store(comm, g);
  SnapshotSpec spec = make_spec(dir, 1);
  gadfly::io::write_snapshot(comm, spec, local);
  EXPECT_EQ(gadfly::io::snapshot_path(spec, 0), dir + "/snap_007.hdf5");
  expect_files_match(spec, g);
  expect_reads_back(comm, dir + "/snap_007", g, 1);       // without .hdf5
  expect_reads_back(comm, dir + "/snap_007.hdf5", g, 1);  // with .hdf5
  EXPECT_FALSE(fs::exists(gadfly::io::snapshot_temp_path(spec, 0)));
}

TEST_F(SnapshotTest, MultiFileRoundTripIsBitwiseWhateverTheRankCount) {
  ParticleStore g = global_store();
  ParticleStore local = local_store(comm, g);
  for (int files : {2, 3, 5}) {
    SnapshotSpec spec = make_spec(dir, files);
    spec.number = files;
    spec.max_concurrent_io = files == 3 ? 2 : 0;
    gadfly::io::write_snapshot(comm, spec, local);
    const std::string nnn = "00" + std::to_string(files);
    EXPECT_EQ(gadfly::io::snapshot_path(spec, 1),
              dir + "/snapdir_" + nnn + "/snap_" + nnn + ".1.hdf5");
    expect_files_match(spec, g);
    expect_reads_back(comm, dir + "/snapdir_" + nnn + "/snap_" + nnn, g, files);
    for (int k = 0; k < files; ++k)
      EXPECT_FALSE(fs::exists(gadfly::io::snapshot_temp_path(spec, k)));
  }
}

// ---- profile checks (what h5py would see) -------------------------------------------------

namespace {

struct AttrInfo {
  H5T_class_t cls = H5T_NO_CLASS;
  std::size_t size = 0;
  bool is_signed = false, variable = false;
  int ndims = -1;
  hsize_t n = 0;
};

AttrInfo attr_info(hid_t loc, const char* name) {
  AttrInfo info;
  if (H5Aexists(loc, name) <= 0) return info;
  H5Handle a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  H5Handle t(H5Aget_type(a.get()), H5Tclose);
  H5Handle s(H5Aget_space(a.get()), H5Sclose);
  info.cls = H5Tget_class(t.get());
  info.size = H5Tget_size(t.get());
  info.is_signed = info.cls == H5T_INTEGER && H5Tget_sign(t.get()) == H5T_SGN_2;
  info.variable = info.cls == H5T_STRING && H5Tis_variable_str(t.get()) > 0;
  info.ndims = H5Sget_simple_extent_ndims(s.get());
  info.n = static_cast<hsize_t>(H5Sget_simple_extent_npoints(s.get()));
  return info;
}

void expect_attr(hid_t loc, const char* name, H5T_class_t cls, std::size_t size, int ndims,
                 hsize_t n, bool is_signed = false) {
  AttrInfo i = attr_info(loc, name);
  EXPECT_EQ(i.cls, cls) << name;
  EXPECT_EQ(i.size, size) << name;
  EXPECT_EQ(i.ndims, ndims) << name;
  EXPECT_EQ(i.n, n) << name;
  if (cls == H5T_INTEGER) {
    EXPECT_EQ(i.is_signed, is_signed) << name;
  }
}

herr_t check_fixed_strings(hid_t loc, const char* name, const H5A_info_t*, void* bad) {
  AttrInfo i = attr_info(loc, name);
  if (i.cls == H5T_STRING && (i.variable || i.size < 1))
    static_cast<std::vector<std::string>*>(bad)->push_back(name);
  return 0;
}

std::vector<std::string> variable_strings(hid_t loc) {
  std::vector<std::string> bad;
  hsize_t idx = 0;
  H5Aiterate2(loc, H5_INDEX_NAME, H5_ITER_NATIVE, &idx, check_fixed_strings, &bad);
  return bad;
}

}  // namespace

TEST_F(SnapshotTest, FileFollowsTheGadgetProfile) {
  ParticleStore g = global_store();
  ParticleStore local = local_store(comm, g);
  SnapshotSpec spec = make_spec(dir, 1);
  spec.box = gadfly::Box::periodic_box(Vec3{10.0, 2.5, 4.0}, 3);  // non-cubic
  gadfly::io::write_snapshot(comm, spec, local);
  H5Handle f(H5Fopen(gadfly::io::snapshot_path(spec, 0).c_str(), H5F_ACC_RDONLY, H5P_DEFAULT),
             H5Fclose);
  ASSERT_TRUE(f.valid());
  // Root groups: Header, PartType0/1/4/5, Parameters, Config, nothing else.
  for (const char* name :
       {"Header", "PartType0", "PartType1", "PartType4", "PartType5", "Parameters", "Config"})
    EXPECT_GT(H5Lexists(f.get(), name, H5P_DEFAULT), 0) << name;
  for (const char* name : {"PartType2", "PartType3", "PartType6", "Units", "Policy", "Constants",
                           "Code", "Cosmology", "FOF", "Group", "Subhalo"})
    EXPECT_LE(H5Lexists(f.get(), name, H5P_DEFAULT), 0) << name;
  H5G_info_t root{};
  H5Gget_info(f.get(), &root);
  EXPECT_EQ(root.nlinks, 7u);

  H5Handle h(H5Gopen2(f.get(), "Header", H5P_DEFAULT), H5Gclose);
  const hid_t hd = h.get();
  expect_attr(hd, "NumPart_ThisFile", H5T_INTEGER, 8, 1, 6);
  expect_attr(hd, "NumPart_Total", H5T_INTEGER, 4, 1, 6);
  expect_attr(hd, "NumPart_Total_HighWord", H5T_INTEGER, 4, 1, 6);
  expect_attr(hd, "MassTable", H5T_FLOAT, 8, 1, 6);
  expect_attr(hd, "Time", H5T_FLOAT, 8, 0, 1);
  expect_attr(hd, "Redshift", H5T_FLOAT, 8, 0, 1);
  expect_attr(hd, "BoxSize", H5T_FLOAT, 8, 0, 1);  // scalar (yt)
  expect_attr(hd, "NumFilesPerSnapshot", H5T_INTEGER, 4, 0, 1, true);
  for (const char* name : {"Omega0", "OmegaLambda", "OmegaBaryon", "HubbleParam", "Time_GYR"})
    expect_attr(hd, name, H5T_FLOAT, 8, 0, 1);
  for (const char* name : {"Flag_Sfr", "Flag_Cooling", "Flag_StellarAge", "Flag_Metals",
                           "Flag_Feedback", "Flag_DoublePrecision", "Flag_IC_Info"})
    expect_attr(hd, name, H5T_INTEGER, 4, 0, 1, true);
  expect_attr(hd, "Flag_Entropy_ICs", H5T_INTEGER, 4, 1, 6);
  EXPECT_EQ(attr_info(hd, "Code").cls, H5T_NO_CLASS) << "Header/Code must not exist";
  EXPECT_EQ(attr_info(hd, "Code_Name").cls, H5T_STRING);
  EXPECT_EQ(attr_info(hd, "Git_commit").cls, H5T_STRING);
  EXPECT_TRUE(variable_strings(hd).empty());

  auto doubles = [](hid_t loc, const char* name) {
    return gadfly::io::h5::read_attribute_doubles(loc, name);
  };
  EXPECT_EQ(doubles(hd, "BoxSize"), std::vector<double>{10.0});     // largest side
  EXPECT_EQ(doubles(hd, "OmegaLambda"), std::vector<double>{0.0});  // not comoving
  EXPECT_EQ(doubles(hd, "Time"), std::vector<double>{0.125});
  EXPECT_NEAR(doubles(hd, "Time_GYR")[0], 0.125 * spec.units.time_gyr(), 1e-15);
  EXPECT_EQ(gadfly::io::h5::read_attribute_string(hd, "Code_Name"), "gadfly");
  std::vector<double> mt = doubles(hd, "MassTable");
  // Type 1 shares one mass; the single type-5 particle trivially does too.
  EXPECT_EQ(mt, (std::vector<double>{0, 0.25, 0, 0, 0, g.mass[g.size() - 1]}));
  std::vector<long long> total = gadfly::io::h5::read_attribute_int64(hd, "NumPart_Total");
  EXPECT_EQ(total, (std::vector<long long>{7, 11, 0, 0, 3, 1}));
  EXPECT_EQ(gadfly::io::h5::read_attribute_int64(hd, "Flag_DoublePrecision")[0], 1);

  // /Parameters: one attribute per parameter with the right type; BoxSize scalar (yt merges it
  // over the header), the three sides in BoxSizeSides.
  H5Handle par(H5Gopen2(f.get(), "Parameters", H5P_DEFAULT), H5Gclose);
  const hid_t pr = par.get();
  expect_attr(pr, "BoxSize", H5T_FLOAT, 8, 0, 1);
  EXPECT_EQ(doubles(pr, "BoxSize"), std::vector<double>{10.0});
  expect_attr(pr, "BoxSizeSides", H5T_FLOAT, 8, 1, 3);
  EXPECT_EQ(doubles(pr, "BoxSizeSides"), (std::vector<double>{10.0, 2.5, 4.0}));
  expect_attr(pr, "MaxSizeTimestep", H5T_FLOAT, 8, 0, 1);
  expect_attr(pr, "NumFilesPerSnapshot", H5T_INTEGER, 8, 0, 1, true);
  expect_attr(pr, "Softenings", H5T_FLOAT, 8, 1, 2);
  EXPECT_EQ(gadfly::io::h5::read_attribute_string(pr, "InitCondFile"), "ics/box");
  EXPECT_EQ(gadfly::io::h5::read_attribute_string(pr, "EmptyString"), "");
  EXPECT_GE(attr_info(pr, "EmptyString").size, 1u);
  for (const char* name : {"Omega0", "OmegaLambda", "HubbleParam", "OmegaBaryon", "Time_GYR",
                           "UnitLength_in_cm", "UnitMass_in_g", "UnitVelocity_in_cm_per_s"})
    expect_attr(pr, name, H5T_FLOAT, 8, 0, 1);
  EXPECT_EQ(doubles(pr, "OmegaLambda"), std::vector<double>{0.0});
  EXPECT_TRUE(variable_strings(pr).empty());

  // /Config: the build options, fixed-length strings of size >= 1, never VORONOI/AMR.
  H5Handle cfg(H5Gopen2(f.get(), "Config", H5P_DEFAULT), H5Gclose);
  EXPECT_EQ(gadfly::io::h5::read_attribute_int64(cfg.get(), "GADFLY_DIM")[0], gadfly::kDim);
  EXPECT_EQ(gadfly::io::h5::read_attribute_string(cfg.get(), "GADFLY_KERNEL"),
            std::string(gadfly::config::kKernelName));
  EXPECT_LE(H5Aexists(cfg.get(), "VORONOI"), 0);
  EXPECT_LE(H5Aexists(cfg.get(), "AMR"), 0);
  EXPECT_TRUE(variable_strings(cfg.get()).empty());

  // Datasets: types, shapes, and the GADGET-4 + SWIFT unit attributes.
  auto dtype_is = [&](const char* name, hid_t expected) {
    H5Handle d(H5Dopen2(f.get(), name, H5P_DEFAULT), H5Dclose);
    H5Handle t(H5Dget_type(d.get()), H5Tclose);
    return H5Tequal(t.get(), expected) > 0;
  };
  EXPECT_TRUE(dtype_is("PartType1/Coordinates", H5T_IEEE_F64LE));
  EXPECT_TRUE(dtype_is("PartType1/ParticleIDs", H5T_STD_U64LE));
  EXPECT_TRUE(dtype_is("PartType4/Masses", H5T_IEEE_F64LE));
  EXPECT_TRUE(dtype_is("PartType1/Masses", H5T_IEEE_F64LE));                  // always written
  EXPECT_LE(H5Lexists(f.get(), "PartType1/InternalEnergy", H5P_DEFAULT), 0);  // gas only
  for (const char* name : {"PartType0/Coordinates", "PartType0/InternalEnergy", "PartType0/Density",
                           "PartType0/SmoothingLength", "PartType5/Velocities"}) {
    H5Handle d(H5Dopen2(f.get(), name, H5P_DEFAULT), H5Dclose);
    ASSERT_TRUE(d.valid()) << name;
    for (const char* a :
         {"a_scaling", "h_scaling", "length_scaling", "mass_scaling", "velocity_scaling", "to_cgs"})
      expect_attr(d.get(), a, H5T_FLOAT, 8, 0, 1);
    for (const char* a : {"U_M exponent", "U_L exponent", "U_t exponent", "U_I exponent",
                          "U_T exponent", "a-scale exponent", "h-scale exponent"})
      expect_attr(d.get(), a, H5T_FLOAT, 4, 1, 1);
    EXPECT_EQ(attr_info(d.get(), "Description").cls, H5T_STRING);
    EXPECT_TRUE(variable_strings(d.get()).empty()) << name;
    EXPECT_EQ(doubles(d.get(), "a_scaling")[0], 0.0) << "zero when not comoving";
  }
  H5Handle c(H5Dopen2(f.get(), "PartType0/Coordinates", H5P_DEFAULT), H5Dclose);
  EXPECT_EQ(doubles(c.get(), "length_scaling")[0], 1.0);
  EXPECT_EQ(doubles(c.get(), "to_cgs")[0], spec.units.length_cm);
  H5Handle v(H5Dopen2(f.get(), "PartType0/Velocities", H5P_DEFAULT), H5Dclose);
  EXPECT_EQ(doubles(v.get(), "U_L exponent")[0], 1.0);
  EXPECT_EQ(doubles(v.get(), "U_t exponent")[0], -1.0);
  H5Handle s(H5Dget_space(c.get()), H5Sclose);
  hsize_t dims[2];
  ASSERT_EQ(H5Sget_simple_extent_ndims(s.get()), 2);
  H5Sget_simple_extent_dims(s.get(), dims, nullptr);
  EXPECT_EQ(dims[0], kCounts[0]);
  EXPECT_EQ(dims[1], 3u);
}

TEST_F(SnapshotTest, ComovingRunsWriteScalingsAndOmegaLambda) {
  ParticleStore g = global_store();
  ParticleStore local = local_store(comm, g);
  SnapshotSpec spec = make_spec(dir, 1);
  spec.comoving = true;
  spec.time = 0.5;
  spec.redshift = 1.0;
  gadfly::io::write_snapshot(comm, spec, local);
  H5Handle f = gadfly::io::h5::open_file(gadfly::io::snapshot_path(spec, 0), false);
  H5Handle h = gadfly::io::h5::open_group(f.get(), "Header");
  EXPECT_EQ(gadfly::io::h5::read_attribute_doubles(h.get(), "OmegaLambda")[0], 0.7);
  EXPECT_EQ(gadfly::io::h5::read_attribute_doubles(h.get(), "Redshift")[0], 1.0);
  EXPECT_FALSE(gadfly::io::h5::has_attribute(h.get(), "Time_GYR"));  // not computable here
  H5Handle c = gadfly::io::h5::open_dataset(f.get(), "PartType0/Coordinates");
  EXPECT_EQ(gadfly::io::h5::read_attribute_doubles(c.get(), "a_scaling")[0], 1.0);
  EXPECT_EQ(gadfly::io::h5::read_attribute_doubles(c.get(), "h_scaling")[0], -1.0);
}

// ---- atomicity ----------------------------------------------------------------------------

namespace {
std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}
}  // namespace

TEST_F(SnapshotTest, FailedWriteLeavesEarlierSnapshotUntouchedAndNoTempFile) {
  ParticleStore g = global_store();
  ParticleStore local = local_store(comm, g);
  for (int files : {1, 3}) {
    SnapshotSpec spec = make_spec(dir, files);
    gadfly::io::write_snapshot(comm, spec, local);
    std::vector<std::string> before;
    for (int k = 0; k < files; ++k)
      before.push_back(file_bytes(gadfly::io::snapshot_path(spec, k)));
    comm.barrier();

    // Second write of the same number fails on the last rank just before it writes its rows.
    spec.time = 0.75;
    const int failing = comm.size() - 1;
    spec.before_write_rows = [&](int) {
      if (comm.rank() == failing) throw std::runtime_error("injected disk failure");
    };
    std::string message;
    try {
      gadfly::io::write_snapshot(comm, spec, local);
    } catch (const gadfly::io::OutputError& e) {
      message = e.what();
    }
    EXPECT_CONTAINS(message, "injected disk failure");
    EXPECT_CONTAINS(message, "snapshot 007");
    std::string root_message = message;
    comm.broadcast(root_message);
    EXPECT_EQ(message, root_message) << "all ranks report the same error";
    comm.barrier();
    for (int k = 0; k < files; ++k) {
      EXPECT_EQ(file_bytes(gadfly::io::snapshot_path(spec, k)), before[k]) << k;
      EXPECT_FALSE(fs::exists(gadfly::io::snapshot_temp_path(spec, k))) << k;
    }
    comm.barrier();
  }
}

TEST_F(SnapshotTest, UncreatableDirectoryIsReportedOnAllRanks) {
  ParticleStore g = global_store();
  ParticleStore local = local_store(comm, g);
  if (comm.is_root()) std::ofstream(dir + "/plainfile") << "x";
  comm.barrier();
  SnapshotSpec spec = make_spec(dir + "/plainfile/sub", 2);
  std::string message;
  try {
    gadfly::io::write_snapshot(comm, spec, local);
  } catch (const gadfly::io::OutputError& e) {
    message = e.what();
  }
  EXPECT_CONTAINS(message, "cannot create directory");
}

TEST_F(SnapshotTest, BadSpecIsRejected) {
  ParticleStore g = global_store();
  ParticleStore local = local_store(comm, g);
  SnapshotSpec spec = make_spec(dir, 1);
  spec.base = "snap.x";
  EXPECT_THROW(gadfly::io::write_snapshot(comm, spec, local), gadfly::InputError);
  spec = make_spec(dir, 1);
  spec.config.push_back({"VORONOI", std::string()});
  EXPECT_THROW(gadfly::io::write_snapshot(comm, spec, local), std::logic_error);
}
