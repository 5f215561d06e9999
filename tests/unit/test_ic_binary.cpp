// IC reader, GADGET legacy binary formats (ICFormat 1 and 2): files written here byte by byte by
// rank 0 (float and double, 32- and 64-bit IDs, both header layouts, both byte orders, one file
// and a set of two) must give exactly the values written, and the same store bit for bit as the
// same particles written as HDF5; every malformed file gives one InputError, the same on every
// rank, naming the file and what was expected.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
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

constexpr double kBox = 10.0;

// The values of particle `id`, as written with `w` bytes per value (4: rounded to float).
double rounded(double v, int w) {
  return w == 4 ? static_cast<double>(static_cast<float>(v)) : v;
}
double pos_of(std::uint64_t id, int d) {
  return 0.999 * kBox * uniform(3 * id + d);  // inside [0, L) also after rounding to float
}
double vel_of(std::uint64_t id, int d) {
  return uniform(7 * id + d) - 0.5;
}
double mass_of(std::uint64_t id) {
  return 1.0 + uniform(11 * id);
}
double u_of(std::uint64_t id) {
  return uniform(13 * id);
}
double hsml_of(std::uint64_t id) {
  return 0.2 + uniform(17 * id);
}

// How to make one binary IC file.
struct BinSpec {
  int format = 1;
  Counts npart{4, 6, 0, 0, 2, 0};  // this file
  std::optional<Counts> totals;    // npartTotal (default: npart)
  int num_files = 1;
  std::uint64_t first_id = 1;          // IDs first_id, first_id + 1, ... in file order
  std::array<double, 6> mass_table{};  // > 0: that type has no entry in MASS
  int float_bytes = 4;
  int id_bytes = 4;
  bool swapped = false;         // opposite byte order to this machine's
  bool gadget4_header = false;  // 192-byte GADGET-4 header instead of GADGET-2's 256 bytes
  bool rho_hsml = false;        // RHO and HSML blocks (a snapshot used as ICs)
  int entropy = 0;              // flag_entropy_instead_u
  std::vector<std::string> order{"POS", "VEL", "ID", "MASS", "U", "RHO", "HSML"};
  std::set<std::string> omit;  // blocks left out
  std::string short_block;     // this block holds one value fewer (markers consistent)
  std::string extra_block;     // format 2: an unknown block written after VEL
  std::function<double(std::uint64_t, int)> pos = pos_of;
};

// Bytes in the file's byte order.
struct Bytes {
  bool swapped = false;
  std::string data;
  template <class T>
  void put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (swapped) std::reverse(b, b + sizeof(T));
    data.append(b, sizeof(T));
  }
  void real(double v, int w) {
    if (w == 4)
      put<float>(static_cast<float>(v));
    else
      put<double>(v);
  }
  void id(std::uint64_t v, int w) {
    if (w == 4)
      put<std::uint32_t>(static_cast<std::uint32_t>(v));
    else
      put<std::uint64_t>(v);
  }
};

std::string label4(const std::string& l) {
  std::string s = l;
  s.resize(4, ' ');
  return s;
}

// One block: in format 2 first the label record, then the Fortran record. Returns the offset
// of the data record's leading marker.
std::size_t put_block(Bytes& out, int format, const std::string& label, const std::string& data) {
  if (format == 2) {
    out.put<std::uint32_t>(8);
    out.data += label4(label);
    out.put<std::uint32_t>(static_cast<std::uint32_t>(data.size() + 8));
    out.put<std::uint32_t>(8);
  }
  const std::size_t at = out.data.size();
  out.put<std::uint32_t>(static_cast<std::uint32_t>(data.size()));
  out.data += data;
  out.put<std::uint32_t>(static_cast<std::uint32_t>(data.size()));
  return at;
}

std::string header_bytes(const BinSpec& s) {
  Bytes h{s.swapped, {}};
  const Counts tot = s.totals ? *s.totals : s.npart;
  if (s.gadget4_header) {
    for (auto n : s.npart) h.put<std::int64_t>(static_cast<std::int64_t>(n));
    for (auto n : tot) h.put<std::int64_t>(static_cast<std::int64_t>(n));
    for (double m : s.mass_table) h.put<double>(m);
    h.put<double>(0.02);  // time
    h.put<double>(49.0);  // redshift
    h.put<double>(kBox);
    h.put<std::int32_t>(s.num_files);
    h.put<std::int32_t>(0);  // alignment
    h.put<std::int64_t>(0);  // Ntrees
    h.put<std::int64_t>(0);  // TotNtrees
    EXPECT_EQ(h.data.size(), 192u);
    return h.data;
  }
  for (auto n : s.npart) h.put<std::int32_t>(static_cast<std::int32_t>(n));
  for (double m : s.mass_table) h.put<double>(m);
  h.put<double>(0.02);
  h.put<double>(49.0);
  h.put<std::int32_t>(0);  // flag_sfr
  h.put<std::int32_t>(0);  // flag_feedback
  for (auto n : tot) h.put<std::uint32_t>(static_cast<std::uint32_t>(n & 0xffffffffu));
  h.put<std::int32_t>(0);  // flag_cooling
  h.put<std::int32_t>(s.num_files);
  h.put<double>(kBox);
  h.put<double>(1.0);      // Omega0
  h.put<double>(0.0);      // OmegaLambda
  h.put<double>(1.0);      // HubbleParam
  h.put<std::int32_t>(0);  // flag_stellarage
  h.put<std::int32_t>(0);  // flag_metals
  for (auto n : tot) h.put<std::uint32_t>(static_cast<std::uint32_t>(n >> 32));
  h.put<std::int32_t>(s.entropy);
  h.data.resize(256, '\0');
  return h.data;
}

// The file as bytes; `at` gets the offset of each block's leading marker.
std::string make_binary(const BinSpec& s, std::map<std::string, std::size_t>* at = nullptr) {
  Bytes out{s.swapped, {}};
  const std::size_t head = put_block(out, s.format, "HEAD", header_bytes(s));
  if (at) (*at)["HEAD"] = head;
  std::uint64_t n_all = 0;
  for (auto n : s.npart) n_all += n;
  const int fw = s.float_bytes;
  for (const std::string& label : s.order) {
    if (s.omit.count(label)) continue;
    Bytes b{s.swapped, {}};
    std::uint64_t id = s.first_id;
    for (int t = 0; t < 6; ++t)
      for (std::uint64_t i = 0; i < s.npart[t]; ++i, ++id) {
        const bool gas = t == 0;
        if (label == "POS")
          for (int d = 0; d < 3; ++d) b.real(s.pos(id, d), fw);
        else if (label == "VEL")
          for (int d = 0; d < 3; ++d) b.real(vel_of(id, d), fw);
        else if (label == "ID")
          b.id(id, s.id_bytes);
        else if (label == "MASS" && s.mass_table[t] == 0)
          b.real(mass_of(id), fw);
        else if (label == "U" && gas)
          b.real(u_of(id), fw);
        else if (label == "RHO" && gas && s.rho_hsml)
          b.real(1.5, fw);
        else if (label == "HSML" && gas && s.rho_hsml)
          b.real(hsml_of(id), fw);
      }
    if (label == s.short_block) b.data.resize(b.data.size() - (label == "ID" ? s.id_bytes : fw));
    if (b.data.empty()) continue;  // GADGET writes no block without particles
    const std::size_t a = put_block(out, s.format, label, b.data);
    if (at) (*at)[label] = a;
    if (label == "VEL" && !s.extra_block.empty())
      put_block(out, s.format, s.extra_block, std::string(4 * n_all, '\x7f'));
  }
  return out.data;
}

// ---- the same particles as GADGET-flavour HDF5 (file types as in the binary file) ----------

void write_hdf5(const std::string& path, const BinSpec& s) {
  H5Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  ASSERT_TRUE(f.valid());
  {
    H5Handle h(H5Gcreate2(f.get(), "Header", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    const Counts tot = s.totals ? *s.totals : s.npart;
    std::vector<std::uint64_t> this_file(s.npart.begin(), s.npart.end()),
        total(tot.begin(), tot.end());
    attr(h.get(), "NumPart_ThisFile", H5T_STD_U64LE, H5T_NATIVE_UINT64, this_file.data(), 6);
    attr(h.get(), "NumPart_Total", H5T_STD_U64LE, H5T_NATIVE_UINT64, total.data(), 6);
    attr(h.get(), "MassTable", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, s.mass_table.data(), 6);
    const double time = 0.02, z = 49, box = kBox;
    attr(h.get(), "Time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &time, 1, true);
    attr(h.get(), "Redshift", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &z, 1, true);
    attr(h.get(), "BoxSize", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &box, 1, true);
    attr(h.get(), "NumFilesPerSnapshot", H5T_STD_I32LE, H5T_NATIVE_INT, &s.num_files, 1, true);
  }
  const hid_t ft = s.float_bytes == 4 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
  const hid_t it = s.id_bytes == 4 ? H5T_STD_U32LE : H5T_STD_U64LE;
  std::uint64_t id = s.first_id;
  for (int t = 0; t < 6; ++t) {
    const std::uint64_t n = s.npart[t];
    if (n == 0) continue;
    H5Handle g(H5Gcreate2(f.get(), ("PartType" + std::to_string(t)).c_str(), H5P_DEFAULT,
                          H5P_DEFAULT, H5P_DEFAULT),
               H5Gclose);
    // Values rounded as in the binary file, then stored with the same file type.
    std::vector<double> pos(3 * n), vel(3 * n), mass(n), u(n), hsml(n);
    std::vector<std::uint64_t> ids(n);
    for (std::uint64_t i = 0; i < n; ++i, ++id) {
      ids[i] = id;
      for (int d = 0; d < 3; ++d) {
        pos[3 * i + d] = rounded(s.pos(id, d), s.float_bytes);
        vel[3 * i + d] = rounded(vel_of(id, d), s.float_bytes);
      }
      mass[i] = rounded(mass_of(id), s.float_bytes);
      u[i] = rounded(u_of(id), s.float_bytes);
      hsml[i] = rounded(hsml_of(id), s.float_bytes);
    }
    dataset(g.get(), "Coordinates", ft, H5T_NATIVE_DOUBLE, pos.data(), {n, 3});
    dataset(g.get(), "Velocities", ft, H5T_NATIVE_DOUBLE, vel.data(), {n, 3});
    dataset(g.get(), "ParticleIDs", it, H5T_NATIVE_UINT64, ids.data(), {n});
    if (s.mass_table[t] == 0) dataset(g.get(), "Masses", ft, H5T_NATIVE_DOUBLE, mass.data(), {n});
    if (t == 0) {
      dataset(g.get(), "InternalEnergy", ft, H5T_NATIVE_DOUBLE, u.data(), {n});
      if (s.rho_hsml) dataset(g.get(), "SmoothingLength", ft, H5T_NATIVE_DOUBLE, hsml.data(), {n});
    }
  }
}

class IcBinaryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (comm.is_root()) {
      char tmpl[] = "/tmp/gadfly_icbin_XXXXXX";
      dir = mkdtemp(tmpl);
    }
    comm.broadcast(dir);
  }
  void TearDown() override {
    EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
    comm.barrier();
    if (comm.is_root()) fs::remove_all(dir);
  }
  std::string path(const std::string& name) const { return dir + "/" + name; }
  // Rank 0 writes the file (bytes changed by `mutate` first); everybody waits for it.
  void make(
      const std::string& name, const BinSpec& spec,
      const std::function<void(std::string&, std::map<std::string, std::size_t>&)>& mutate = {}) {
    if (comm.is_root()) {
      std::map<std::string, std::size_t> at;
      std::string bytes = make_binary(spec, &at);
      if (mutate) mutate(bytes, at);
      std::ofstream(path(name), std::ios::binary) << bytes;
    }
    comm.barrier();
  }
  void make_hdf5(const std::string& name, const BinSpec& spec) {
    if (comm.is_root()) write_hdf5(path(name), spec);
    comm.barrier();
  }
  IcData read(const std::string& name, int format, ParticleStore& p) {
    IcReadOptions opts;
    opts.format = format;
    return gadfly::io::read_initial_conditions(comm, path(name), opts, p);
  }
  // The InputError message, checked to be the same on every rank.
  std::string read_error(const std::string& name, int format) {
    ParticleStore p;
    std::string message;
    try {
      read(name, format, p);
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
  // Every local particle holds exactly what spec wrote for its ID; all IDs arrived once.
  void expect_written_values(const ParticleStore& p, const IcData& d, const BinSpec& s,
                             std::uint64_t n_expected) {
    const int w = s.float_bytes;
    int failures = 0;
    for (std::size_t i = 0; i < p.size() && failures < 5; ++i) {
      const std::uint64_t id = p.id[i];
      const int t = p.type[i];
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        ok = ok && p.pos[i][k] == rounded(s.pos(id, k), w);
        ok = ok && p.vel[i][k] == rounded(vel_of(id, k), w);
      }
      ok = ok && p.mass[i] == (s.mass_table[t] > 0 ? s.mass_table[t] : rounded(mass_of(id), w));
      if (t == 0) {
        ok = ok && p.u[i] == rounded(u_of(id), w);
        if (s.rho_hsml) ok = ok && p.hsml[i] == rounded(hsml_of(id), w);
      }
      EXPECT_TRUE(ok) << "particle " << i << " (ID " << id << ", type " << t << ") on rank "
                      << comm.rank();
      failures += ok ? 0 : 1;
    }
    EXPECT_EQ(p.n_gas(), p.count_by_type()[0]);
    for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p.type[i] == 0, i < p.n_gas());
    std::vector<std::uint64_t> ids = comm.allgatherv(p.id);
    std::set<std::uint64_t> unique(ids.begin(), ids.end());
    EXPECT_EQ(ids.size(), n_expected);
    EXPECT_EQ(unique.size(), n_expected);
    EXPECT_EQ(*unique.begin(), 1u);
    EXPECT_EQ(*unique.rbegin(), n_expected);
    EXPECT_EQ(d.has_smoothing_length, s.rho_hsml);
    EXPECT_EQ(d.header.redshift, 49.0);
    EXPECT_EQ(d.header.time, 0.02);
    EXPECT_EQ(d.header.mass_table, s.mass_table);
    EXPECT_EQ(d.box.len, (Vec3{kBox, kBox, kBox}));
    EXPECT_TRUE(d.box.periodic[0] && d.box.periodic[1] && d.box.periodic[2]);
  }
  Communicator comm;
  std::string dir;
};

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// The columns the reader fills, bit for bit.
void expect_same_store(const ParticleStore& a, const ParticleStore& b, bool hsml) {
  EXPECT_TRUE(same_bits(a.pos, b.pos));
  EXPECT_TRUE(same_bits(a.vel, b.vel));
  EXPECT_TRUE(same_bits(a.mass, b.mass));
  EXPECT_TRUE(same_bits(a.id, b.id));
  EXPECT_TRUE(same_bits(a.type, b.type));
  EXPECT_TRUE(same_bits(a.u, b.u));
  if (hsml) {
    EXPECT_TRUE(same_bits(a.hsml, b.hsml));
  }
}

}  // namespace

// ---- files that must be read ----------------------------------------------------------------

TEST_F(IcBinaryTest, Format1FloatAnd32BitIdsWithAMassTableType) {
  BinSpec s;
  s.mass_table = {0, 0.25, 0, 0, 0, 0};  // DM from the table, gas and stars in MASS
  make("ics", s);
  ParticleStore p;
  IcData d = read("ics", 1, p);
  EXPECT_EQ(d.header.num_total, (Counts{4, 6, 0, 0, 2, 0}));
  EXPECT_EQ(d.header.format, 1);
  EXPECT_EQ(d.header.flavour, "GADGET");
  EXPECT_FALSE(d.header.entropy_ics);
  EXPECT_EQ(d.files, std::vector<std::string>{path("ics")});
  expect_written_values(p, d, s, 12);
  // Balanced contiguous shares per type, as for HDF5.
  const auto counts = p.count_by_type();
  const std::uint64_t r = comm.rank(), n = comm.size();
  for (int t = 0; t < 6; ++t)
    EXPECT_EQ(counts[t], d.header.num_total[t] * (r + 1) / n - d.header.num_total[t] * r / n);
}

TEST_F(IcBinaryTest, Format1DoubleAnd64BitIdsWithRhoAndHsml) {
  BinSpec s;
  s.float_bytes = 8;
  s.id_bytes = 8;
  s.rho_hsml = true;
  make("snap.gadget", s);  // a single file named as given, no suffix added
  ParticleStore p;
  IcData d = read("snap.gadget", 1, p);
  expect_written_values(p, d, s, 12);
}

TEST_F(IcBinaryTest, Format2LabelsInAnyOrderUnknownBlocksSkipped) {
  for (int fw : {4, 8})
    for (int iw : {4, 8}) {
      BinSpec s;
      s.format = 2;
      s.float_bytes = fw;
      s.id_bytes = iw;
      s.rho_hsml = fw == 8;
      s.order = {"ID", "POS", "VEL", "HSML", "U", "RHO", "MASS"};
      s.extra_block = "POT";
      s.mass_table = {0, 0, 0, 0, 3.0, 0};
      make("ics2", s);
      ParticleStore p;
      IcData d = read("ics2", 2, p);
      EXPECT_EQ(d.header.format, 2);
      expect_written_values(p, d, s, 12);
      comm.barrier();
    }
}

TEST_F(IcBinaryTest, SwappedByteOrderIsDetectedInBothFormats) {
  for (int format : {1, 2})
    for (bool g4 : {false, true}) {
      BinSpec s;
      s.format = format;
      s.swapped = true;
      s.gadget4_header = g4;
      s.float_bytes = format == 1 ? 4 : 8;
      s.id_bytes = 8;
      s.rho_hsml = true;
      make("swapped", s);
      ParticleStore p;
      IcData d = read("swapped", format, p);
      expect_written_values(p, d, s, 12);
      comm.barrier();
    }
}

TEST_F(IcBinaryTest, Gadget4HeaderLayout) {
  for (int format : {1, 2}) {
    BinSpec s;
    s.format = format;
    s.gadget4_header = true;
    s.mass_table = {0, 0.5, 0, 0, 0, 0};
    make("g4", s);
    ParticleStore p;
    IcData d = read("g4", format, p);
    EXPECT_EQ(d.header.num_total, (Counts{4, 6, 0, 0, 2, 0}));
    expect_written_values(p, d, s, 12);
    comm.barrier();
  }
}

TEST_F(IcBinaryTest, TwoFileSetFromTheBaseOrTheFirstFile) {
  const Counts total{5, 7, 0, 1, 0, 2};
  const std::vector<Counts> per_file{{2, 3, 0, 0, 0, 1}, {3, 4, 0, 1, 0, 1}};
  for (int format : {1, 2}) {
    std::uint64_t id = 1;
    for (int k = 0; k < 2; ++k) {
      BinSpec s;
      s.format = format;
      s.npart = per_file[k];
      s.totals = total;
      s.num_files = 2;
      s.first_id = id;
      s.gadget4_header = format == 2;
      s.mass_table = {0, 0.75, 0, 0, 0, 0};
      for (auto c : per_file[k]) id += c;
      make("set." + std::to_string(k), s);
    }
    for (const char* name : {"set", "set.0"}) {
      ParticleStore p;
      IcData d = read(name, format, p);
      EXPECT_EQ(d.header.num_files, 2);
      EXPECT_EQ(d.files, (std::vector<std::string>{path("set.0"), path("set.1")}));
      EXPECT_EQ(d.header.num_total, total);
      BinSpec s;
      s.mass_table = {0, 0.75, 0, 0, 0, 0};
      expect_written_values(p, d, s, 15);
    }
    comm.barrier();
  }
}

TEST_F(IcBinaryTest, SingleFileNamedDotZeroIsFoundFromTheBase) {
  BinSpec s;
  make("one.0", s);
  ParticleStore p;
  IcData d = read("one", 1, p);
  EXPECT_EQ(d.files, std::vector<std::string>{path("one.0")});
  expect_written_values(p, d, s, 12);
}

TEST_F(IcBinaryTest, SameParticlesAsHdf5GiveTheSameStoreBitForBit) {
  struct Case {
    int format, fw, iw;
    bool hsml;
    std::array<double, 6> table;
  };
  for (const Case& c : {Case{1, 4, 4, false, {0, 0.25, 0, 0, 0, 0}}, Case{2, 8, 8, true, {}},
                        Case{1, 8, 4, true, {0, 0, 0, 0, 2.0, 0}}, Case{2, 4, 8, false, {}}}) {
    BinSpec s;
    s.format = c.format;
    s.float_bytes = c.fw;
    s.id_bytes = c.iw;
    s.rho_hsml = c.hsml;
    s.mass_table = c.table;
    // Particles a little outside the box: both readers wrap them the same way.
    s.pos = [](std::uint64_t id, int d) { return pos_of(id, d) + (id % 5 == 0 ? kBox : 0.0); };
    make("bin", s);
    make_hdf5("h5.hdf5", s);
    ParticleStore pb, ph;
    IcData db = read("bin", c.format, pb);
    IcData dh = read("h5", 3, ph);
    expect_same_store(pb, ph, c.hsml);
    EXPECT_EQ(db.header.num_total, dh.header.num_total);
    EXPECT_EQ(db.header.mass_table, dh.header.mass_table);
    EXPECT_EQ(db.header.time, dh.header.time);
    EXPECT_EQ(db.header.redshift, dh.header.redshift);
    EXPECT_EQ(db.box.len, dh.box.len);
    EXPECT_EQ(db.has_smoothing_length, dh.has_smoothing_length);
    EXPECT_EQ(db.wrapped_count, dh.wrapped_count);
    EXPECT_GT(db.wrapped_count, 0u);
    comm.barrier();
  }
}

TEST_F(IcBinaryTest, EntropyFlagIsPassedOn) {
  BinSpec s;
  s.entropy = 1;
  make("ent", s);
  ParticleStore p;
  EXPECT_TRUE(read("ent", 1, p).header.entropy_ics);  // the run refuses it, as for HDF5
}

// ---- files that must be refused --------------------------------------------------------------

TEST_F(IcBinaryTest, MissingFileNamesBothCandidatesAndAnHdf5Neighbour) {
  make_hdf5("only.hdf5", BinSpec{});
  const std::string e = read_error("only", 1);
  EXPECT_CONTAINS(e, "IC file not found");
  EXPECT_CONTAINS(e, "'" + path("only.0") + "', '" + path("only") + "'");
  EXPECT_CONTAINS(e, "HDF5 ICs need ICFormat 3");
}

TEST_F(IcBinaryTest, WrongFormatIsNamed) {
  BinSpec s2;
  s2.format = 2;
  make("f2", s2);
  make("f1", BinSpec{});
  make_hdf5("h.hdf5", BinSpec{});
  std::string e = read_error("f2", 1);
  EXPECT_CONTAINS(e, "IC file '" + path("f2") + "'");
  EXPECT_CONTAINS(e, "this is GADGET binary format 2; expected format 1 (set ICFormat 2)");
  e = read_error("f1", 2);
  EXPECT_CONTAINS(e, "this is GADGET binary format 1; expected format 2 (set ICFormat 1)");
  EXPECT_CONTAINS(read_error("h.hdf5", 1), "is an HDF5 file; expected GADGET binary format 1");
  if (comm.is_root()) std::ofstream(path("text")) << "NumPart 12\n";
  comm.barrier();
  EXPECT_CONTAINS(read_error("text", 1), "not a GADGET binary format-1 file");
  if (comm.is_root()) std::ofstream(path("tiny")) << "ab";
  comm.barrier();
  EXPECT_CONTAINS(read_error("tiny", 2), "holds 2 bytes; truncated or empty");
}

TEST_F(IcBinaryTest, TruncatedFile) {
  for (int format : {1, 2}) {
    BinSpec s;
    s.format = format;
    make("cut", s, [](std::string& b, std::map<std::string, std::size_t>& at) {
      b.resize(at["VEL"] + 20);  // inside the VEL data
    });
    const std::string e = read_error("cut", format);
    EXPECT_CONTAINS(e, "IC file '" + path("cut") + "'");
    EXPECT_CONTAINS(e, "VEL block");
    EXPECT_CONTAINS(e, "announces 144 bytes but the file ends at byte");
    EXPECT_CONTAINS(e, "truncated file?");
    comm.barrier();
  }
}

TEST_F(IcBinaryTest, BadRecordMarker) {
  BinSpec s;
  std::size_t trailing = 0;
  make("marker", s, [&](std::string& b, std::map<std::string, std::size_t>& at) {
    trailing = at["VEL"] + 4 + 144;
    const std::uint32_t wrong = 145;
    std::memcpy(&b[trailing], &wrong, 4);
  });
  comm.broadcast(trailing);
  const std::string e = read_error("marker", 1);
  EXPECT_CONTAINS(e,
                  "IC file '" + path("marker") + "': the VEL block: record markers disagree: 144");
  EXPECT_CONTAINS(e, "but 145 at byte offset " + std::to_string(trailing));
  // A header record of the wrong length (format 2 finds it after the label).
  BinSpec s2;
  s2.format = 2;
  make("head", s2, [](std::string& b, std::map<std::string, std::size_t>& at) {
    const std::uint32_t wrong = 200;
    std::memcpy(&b[at["HEAD"]], &wrong, 4);
    std::memcpy(&b[at["HEAD"] + 4 + 200], &wrong, 4);
  });
  EXPECT_CONTAINS(read_error("head", 2),
                  "holds 200 bytes; expected 256 (GADGET-2 header) or 192 (GADGET-4 header");
}

TEST_F(IcBinaryTest, WrongBlockSize) {
  BinSpec s;
  s.id_bytes = 8;
  s.short_block = "ID";
  make("short", s);
  std::string e = read_error("short", 1);
  EXPECT_CONTAINS(e, "IC file '" + path("short") + "': the ID block (record at byte offset ");
  EXPECT_CONTAINS(e,
                  "holds 88 bytes; expected 12 values for npart = [4, 6, 0, 0, 2, 0], each of "
                  "4 or 8 bytes (48 or 96 bytes, for 32- or 64-bit IDs)");
  BinSpec m;
  m.format = 2;
  m.mass_table = {0, 0.5, 0, 0, 0, 0};
  m.short_block = "MASS";
  make("shortmass", m);
  e = read_error("shortmass", 2);
  EXPECT_CONTAINS(e, "the MASS block (record at byte offset ");
  EXPECT_CONTAINS(e,
                  "holds 20 bytes; expected 6 values, one per particle of the types with "
                  "massarr = 0 (0, 4), each of 4 or 8 bytes (24 or 48 bytes");
}

TEST_F(IcBinaryTest, MissingBlock) {
  BinSpec s2;
  s2.format = 2;
  s2.omit = {"MASS"};
  make("nomass", s2);
  std::string e = read_error("nomass", 2);
  EXPECT_CONTAINS(e,
                  "IC file '" + path("nomass") +
                      "': no block labelled 'MASS'; expected the "
                      "MASS block with 12 values, one per particle of the types with massarr = 0 "
                      "(0, 1, 4)");
  BinSpec s1;
  s1.omit = {"U"};
  make("nou", s1);
  e = read_error("nou", 1);
  EXPECT_CONTAINS(e, "IC file '" + path("nou") + "': the file ends at byte offset ");
  EXPECT_CONTAINS(e,
                  "after the MASS block; expected the U block with 4 values, one per gas "
                  "particle (npart[0]) (truncated file?)");
  // Format 1 has no labels: a missing VEL makes ID's record the wrong size for VEL.
  BinSpec v;
  v.omit = {"VEL"};
  make("novel", v);
  EXPECT_CONTAINS(read_error("novel", 1), "the VEL block (record at byte offset ");
}

TEST_F(IcBinaryTest, CountsInconsistentAcrossFiles) {
  // File 1 claims other totals than file 0.
  BinSpec a;
  a.npart = {2, 3, 0, 0, 0, 0};
  a.totals = Counts{4, 6, 0, 0, 0, 0};
  a.num_files = 2;
  make("t.0", a);
  BinSpec b = a;
  b.npart = {2, 3, 0, 0, 0, 0};
  b.totals = Counts{4, 7, 0, 0, 0, 0};
  b.first_id = 6;
  make("t.1", b);
  std::string e = read_error("t", 1);
  EXPECT_CONTAINS(e, "IC file '" + path("t.1") +
                         "': header npartTotal[1] = 7 disagrees with 6 in '" + path("t.0") + "'");
  // Totals agree but the files hold fewer particles than they say.
  b.totals = a.totals;
  b.npart = {2, 2, 0, 0, 0, 0};
  make("t.1", b);
  e = read_error("t", 1);
  EXPECT_CONTAINS(e, "IC file '" + path("t.0") +
                         "': header npartTotal[1] = 6 but the sum of "
                         "npart[1] over 2 file(s) is 5; expected them to agree");
}

TEST_F(IcBinaryTest, SetFilesMustExistAndAgree) {
  BinSpec a;
  a.num_files = 2;
  a.totals = Counts{8, 12, 0, 0, 4, 0};
  make("m.0", a);
  EXPECT_CONTAINS(read_error("m", 1), "IC file '" + path("m.1") + "' not found: '" + path("m.0") +
                                          "' says num_files = 2");
  BinSpec b = a;
  b.first_id = 13;
  b.mass_table = {0, 0.5, 0, 0, 0, 0};
  make("m.1", b);
  EXPECT_CONTAINS(read_error("m", 1), "IC file '" + path("m.1") +
                                          "': header massarr[1] = 0.5 "
                                          "disagrees with 0 in '" +
                                          path("m.0") + "'");
  make("lonely", a);  // num_files 2 but not named <base>.0
  EXPECT_CONTAINS(read_error("lonely", 1),
                  "header num_files = 2 but a multi-file set must be named <base>.0 ... <base>.1");
}

TEST_F(IcBinaryTest, SharedValueChecksNameTheBlock) {
  BinSpec s;
  s.pos = [](std::uint64_t id, int d) {
    return id == 7 && d == 1 ? std::numeric_limits<double>::quiet_NaN() : pos_of(id, d);
  };
  make("nan", s);
  EXPECT_CONTAINS(read_error("nan", 1),
                  "IC file '" + path("nan") +
                      "': POS block (Coordinates), "
                      "type 1 row 2 (ParticleID 7) holds nan; expected finite");
  // Duplicate IDs over two files: the global check reports them as for HDF5.
  BinSpec a;
  a.num_files = 2;
  a.totals = Counts{8, 12, 0, 0, 4, 0};
  a.format = 2;
  make("dup.0", a);
  make("dup.1", a);  // same IDs 1..12 again
  const std::string e = read_error("dup", 2);
  EXPECT_CONTAINS(e, "duplicate ParticleIDs: ID 1 occurs 2 times (PartType0 row 0 of '" +
                         path("dup.0") + "', PartType0 row 0 of '" + path("dup.1") + "')");
}

TEST_F(IcBinaryTest, HeaderValuesAreChecked) {
  BinSpec s;
  s.mass_table = {0, -1, 0, 0, 0, 0};
  make("negmass", s);
  EXPECT_CONTAINS(read_error("negmass", 1), "header massarr[1] = -1; expected a mass >= 0");
  BinSpec z;
  z.npart = {};
  make("empty", z);
  EXPECT_CONTAINS(read_error("empty", 1), "holds no particles");
  ParticleStore p;
  IcReadOptions opts;
  opts.format = 4;
  try {
    gadfly::io::read_initial_conditions(comm, path("empty"), opts, p);
    ADD_FAILURE() << "ICFormat 4 accepted";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), "ICFormat = 4; expected 1 or 2 (GADGET binary) or 3 (HDF5)");
  }
}
