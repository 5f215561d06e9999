// GADGET's legacy binary initial conditions, ICFormat 1 and 2 (docs/snapshot-format.md "Initial
// conditions"). The formats, as this file reads them:
//
// * Format 1 (GADGET-2 user guide, section 6.3): a sequence of unformatted Fortran records, each
//   a 4-byte length, the data, and the same length again. The first record is the header; then
//   come the blocks POS (3 floats per particle), VEL (3), ID (1 integer), MASS (1 float per
//   particle of the types whose header mass is 0), U (gas), and in snapshots used as ICs RHO and
//   HSML (gas). Within a block the particles are ordered by type, 0 to 5. Blocks without any
//   particle are not written. GADGET-4 (src/io/io.cc, read_file with FILEFORMAT_LEGACY1) infers
//   the bytes per value from the record length, as done here: float or double, 32- or 64-bit IDs.
// * Format 2 (section 6.4): every block, the header included, is preceded by an 8-byte record
//   holding a 4-character label ("HEAD", "POS ", ...) and the size of the next record. The blocks
//   are found by label (GADGET-4 io.cc find_block), so their order is free and unknown blocks
//   are skipped.
// * The header (GADGET-4 src/io/snap_io.h): either the 256-byte GADGET-2 layout (GADGET-2, MUSIC,
//   monofonIC, N-GenIC, GADGET-4 built with GADGET2_HEADER) or the 192-byte layout that GADGET-4
//   writes by default (64-bit counts, no flags).
//
// Each file's byte order is detected from its first record marker; a swapped file is read with
// every value byte-swapped.
#include "ic_binary.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "byte_text.hpp"
#include "gadfly/base/error.hpp"

namespace gadfly::io::detail {
namespace {

constexpr std::uint32_t kGadget2HeaderBytes = 256;
constexpr std::uint32_t kGadget4HeaderBytes = 192;  // NTYPES = 6
constexpr std::uint32_t kLabelRecordBytes = 8;
constexpr std::size_t kChunkValues = std::size_t{1} << 20;  // values per read in read_binary_rows

[[noreturn]] void bad(const std::string& file, const std::string& what) {
  throw InputError("IC file " + quoted(file) + ": " + what);
}

std::uint32_t bswap32(std::uint32_t v) {
  return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
}

void reverse_bytes(char* p, std::size_t n) {
  std::reverse(p, p + n);
}

// A value of type T at byte `at` of a buffer in the file's byte order.
template <class T>
T value_at(const char* buf, std::size_t at, bool swapped) {
  char b[sizeof(T)];
  std::memcpy(b, buf + at, sizeof(T));
  if (swapped) reverse_bytes(b, sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

std::string counts_text(const std::array<std::uint64_t, kNumTypes>& n) {
  std::string s = "[";
  for (int t = 0; t < kNumTypes; ++t) s += (t ? ", " : "") + std::to_string(n[t]);
  return s + "]";
}

// The label as text, non-printable bytes as \xNN.
std::string printable(const char* label, std::size_t n) {
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(label[i]);
    if (c >= 32 && c < 127) {
      s += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      s += hex;
    }
  }
  return s;
}

// An IC file opened by rank 0 for the scan: bounds-checked reads in the file's byte order.
class ScanFile {
 public:
  explicit ScanFile(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) bad(path, "cannot be opened for reading");
    in_.seekg(0, std::ios::end);
    size_ = static_cast<std::uint64_t>(in_.tellg());
    in_.seekg(0);
  }
  const std::string& path() const { return path_; }
  std::uint64_t size() const { return size_; }
  // Raw bytes at `at`; `what` names what they should be in the truncation error.
  void read(std::uint64_t at, void* dst, std::size_t n, const std::string& what) {
    if (at + n > size_)
      bad(path_, "the file ends at byte " + std::to_string(size_) + " inside " + what + " (bytes " +
                     std::to_string(at) + " to " + std::to_string(at + n) +
                     " expected): truncated file?");
    in_.seekg(static_cast<std::streamoff>(at));
    in_.read(static_cast<char*>(dst), static_cast<std::streamsize>(n));
    if (!in_) bad(path_, "read error at byte offset " + std::to_string(at) + " in " + what);
  }
  std::uint32_t marker(std::uint64_t at, const std::string& what) {
    std::uint32_t v;
    read(at, &v, 4, what);
    return swapped ? bswap32(v) : v;
  }
  bool swapped = false;

 private:
  std::string path_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

// One Fortran record: both markers checked, and that the file holds all of it.
struct Record {
  std::uint64_t begin = 0;  // offset of the leading marker
  std::uint64_t data = 0;   // offset of the first data byte
  std::uint32_t bytes = 0;  // data length
  std::uint64_t end() const { return data + bytes + 4; }
};

Record read_record(ScanFile& f, std::uint64_t at, const std::string& what) {
  Record r;
  r.begin = at;
  r.data = at + 4;
  r.bytes = f.marker(at, "the leading record marker of " + what);
  if (r.data + r.bytes + 4 > f.size())
    bad(f.path(), what + ": the record at byte offset " + std::to_string(at) + " announces " +
                      std::to_string(r.bytes) + " bytes but the file ends at byte " +
                      std::to_string(f.size()) + "; expected " + std::to_string(r.bytes) +
                      " data bytes and a trailing 4-byte marker (truncated file?)");
  const std::uint32_t trailing = f.marker(r.data + r.bytes, "the trailing marker of " + what);
  if (trailing != r.bytes)
    bad(f.path(), what + ": record markers disagree: " + std::to_string(r.bytes) +
                      " at byte offset " + std::to_string(at) + " but " + std::to_string(trailing) +
                      " at byte offset " + std::to_string(r.data + r.bytes) +
                      "; expected the same length before and after the data (corrupt file)");
  return r;
}

// The header of one file, in GADGET's terms.
struct RawHeader {
  std::array<std::uint64_t, kNumTypes> npart{};  // this file
  std::array<std::uint64_t, kNumTypes> total{};  // npartTotal (+ high word << 32)
  std::array<double, kNumTypes> mass{};          // massarr
  double time = 0, redshift = 0, box = 0;
  int num_files = 1;
  bool entropy = false;
  std::string kind;
};

RawHeader parse_header(const ScanFile& f, const std::vector<char>& h) {
  RawHeader r;
  const bool sw = f.swapped;
  auto count = [&](long long v, const char* name, int t) {
    if (v < 0)
      bad(f.path(), std::string("header ") + name + "[" + std::to_string(t) +
                        "] = " + std::to_string(v) + "; expected a count >= 0");
    return static_cast<std::uint64_t>(v);
  };
  if (h.size() == kGadget2HeaderBytes) {
    // GADGET-2 io_header (user guide table 4): npart int[6] @0, massarr double[6] @24, time
    // @72, redshift @80, flag_sfr @88, flag_feedback @92, npartTotal uint[6] @96,
    // flag_cooling @120, num_files @124, BoxSize @128, Omega0 @136, OmegaLambda @144,
    // HubbleParam @152, flag_stellarage @160, flag_metals @164, npartTotalHighWord uint[6]
    // @168, flag_entropy_instead_u @192, padding to 256.
    r.kind = "GADGET-2";
    for (int t = 0; t < kNumTypes; ++t) {
      r.npart[t] = count(value_at<std::int32_t>(h.data(), 4 * t, sw), "npart", t);
      r.mass[t] = value_at<double>(h.data(), 24 + 8 * t, sw);
      const std::uint64_t low = value_at<std::uint32_t>(h.data(), 96 + 4 * t, sw);
      const std::uint64_t high = value_at<std::uint32_t>(h.data(), 168 + 4 * t, sw);
      r.total[t] = low + (high << 32);
    }
    r.time = value_at<double>(h.data(), 72, sw);
    r.redshift = value_at<double>(h.data(), 80, sw);
    r.num_files = value_at<std::int32_t>(h.data(), 124, sw);
    r.box = value_at<double>(h.data(), 128, sw);
    r.entropy = value_at<std::int32_t>(h.data(), 192, sw) != 0;
  } else {
    // GADGET-4 io_header without GADGET2_HEADER: npart long long[6] @0, npartTotal long
    // long[6] @48, mass double[6] @96, time @144, redshift @152, BoxSize @160, num_files int
    // @168, Ntrees, TotNtrees long long @176, @184.
    r.kind = "GADGET-4";
    for (int t = 0; t < kNumTypes; ++t) {
      r.npart[t] = count(value_at<std::int64_t>(h.data(), 8 * t, sw), "npart", t);
      r.total[t] = count(value_at<std::int64_t>(h.data(), 48 + 8 * t, sw), "npartTotal", t);
      r.mass[t] = value_at<double>(h.data(), 96 + 8 * t, sw);
    }
    r.time = value_at<double>(h.data(), 144, sw);
    r.redshift = value_at<double>(h.data(), 152, sw);
    r.box = value_at<double>(h.data(), 160, sw);
    r.num_files = value_at<std::int32_t>(h.data(), 168, sw);
  }
  for (int t = 0; t < kNumTypes; ++t)
    if (!std::isfinite(r.mass[t]) || r.mass[t] < 0)
      bad(f.path(), "header massarr[" + std::to_string(t) + "] = " + fmt(r.mass[t]) +
                        "; expected a mass >= 0 (0: the masses are in the MASS block)");
  if (!std::isfinite(r.box) || r.box < 0)
    bad(f.path(), "header BoxSize = " + fmt(r.box) + "; expected a finite side >= 0");
  if (r.num_files < 1) r.num_files = 1;  // GADGET: num_files <= 1 is a single file
  return r;
}

const char* const kLabels[kNumBinaryBlocks] = {"POS", "VEL", "ID", "MASS", "U", "RHO", "HSML"};

std::string block_name(BinaryBlock b) {
  return "the " + binary_label(b) + " block";
}

// Values per file of each block (0: the block is not expected) and what they are.
struct Expected {
  std::array<std::uint64_t, kNumBinaryBlocks> values{};
  std::array<int, kNumBinaryBlocks> components{};
  std::uint64_t n_all = 0, n_gas = 0, n_mass = 0;
};

Expected expected_values(const RawHeader& h) {
  Expected e;
  for (int t = 0; t < kNumTypes; ++t) {
    e.n_all += h.npart[t];
    if (h.mass[t] == 0) e.n_mass += h.npart[t];
  }
  e.n_gas = h.npart[0];
  const std::uint64_t n[kNumBinaryBlocks] = {e.n_all, e.n_all, e.n_all, e.n_mass,
                                             e.n_gas, e.n_gas, e.n_gas};
  const int c[kNumBinaryBlocks] = {3, 3, 1, 1, 1, 1, 1};
  for (int b = 0; b < kNumBinaryBlocks; ++b) {
    e.values[b] = n[b] * c[b];
    e.components[b] = c[b];
  }
  return e;
}

// Whose values a block holds, for messages.
std::string holders(BinaryBlock b, const RawHeader& h, const Expected& e) {
  const int c = e.components[static_cast<int>(b)];
  const std::string per = c == 3 ? "3 x " : "";
  switch (b) {
    case BinaryBlock::Mass: {
      std::string types;
      for (int t = 0; t < kNumTypes; ++t)
        if (h.mass[t] == 0 && h.npart[t] > 0)
          types += (types.empty() ? "" : ", ") + std::to_string(t);
      const std::string what = " values, one per particle of the types with massarr = 0 (";
      return std::to_string(e.n_mass) + what + types + ")";
    }
    case BinaryBlock::U:
    case BinaryBlock::Rho:
    case BinaryBlock::Hsml:
      return std::to_string(e.n_gas) + " values, one per gas particle (npart[0])";
    default:
      return per + std::to_string(e.n_all) + " values for npart = " + counts_text(h.npart);
  }
}

// The bytes per value of a block whose record holds `bytes`, or throw.
std::uint32_t value_width(const ScanFile& f, BinaryBlock b, const Record& r, const RawHeader& h,
                          const Expected& e) {
  const std::uint64_t values = e.values[static_cast<int>(b)];
  for (std::uint32_t w : {4u, 8u})
    if (values * w == r.bytes) return w;
  const bool ids = b == BinaryBlock::Id;
  bad(f.path(), block_name(b) + " (record at byte offset " + std::to_string(r.begin) + ") holds " +
                    std::to_string(r.bytes) + " bytes; expected " + holders(b, h, e) +
                    ", each of 4 or 8 bytes (" + std::to_string(values * 4) + " or " +
                    std::to_string(values * 8) + " bytes" +
                    (ids ? ", for 32- or 64-bit IDs" : ", for float or double") + ")");
}

std::string missing_text(BinaryBlock b, const RawHeader& h, const Expected& e) {
  return "expected " + block_name(b) + " with " + holders(b, h, e);
}

// Locate the blocks of one file and check their sizes against its header.
BinaryFile scan_blocks(ScanFile& f, int format, std::uint64_t pos, const RawHeader& h) {
  BinaryFile out;
  out.swapped = f.swapped;
  const Expected e = expected_values(h);
  auto place = [&](BinaryBlock b, const Record& r) {
    out.blocks[static_cast<int>(b)] = {r.data, value_width(f, b, r, h, e)};
  };
  if (format == 1) {
    std::string after = "the header";
    for (BinaryBlock b :
         {BinaryBlock::Pos, BinaryBlock::Vel, BinaryBlock::Id, BinaryBlock::Mass, BinaryBlock::U}) {
      if (e.values[static_cast<int>(b)] == 0) continue;
      if (pos >= f.size())
        bad(f.path(), "the file ends at byte offset " + std::to_string(pos) + " after " + after +
                          "; " + missing_text(b, h, e) + " (truncated file?)");
      const Record r = read_record(f, pos, block_name(b));
      place(b, r);
      pos = r.end();
      after = block_name(b);
    }
    // Snapshots used as ICs go on with RHO and HSML (gas), then blocks gadfly does not read.
    for (BinaryBlock b : {BinaryBlock::Rho, BinaryBlock::Hsml}) {
      if (e.n_gas == 0 || pos + 4 > f.size()) break;
      const std::uint32_t m = f.marker(pos, block_name(b));
      if (m != e.n_gas * 4 && m != e.n_gas * 8) break;
      const Record r = read_record(f, pos, block_name(b));
      place(b, r);
      pos = r.end();
    }
    return out;
  }
  // Format 2: label records name the blocks.
  std::array<bool, kNumBinaryBlocks> seen{};
  while (pos < f.size()) {
    const Record lab = read_record(f, pos, "the label record");
    if (lab.bytes != kLabelRecordBytes)
      bad(f.path(), "the record at byte offset " + std::to_string(pos) + " holds " +
                        std::to_string(lab.bytes) +
                        " bytes; expected an 8-byte label record (4-character block label and "
                        "the size of the next record) before every block of format 2");
    char label[4];
    f.read(lab.data, label, 4, "a block label");
    std::string name(label, 4);
    while (!name.empty() && (name.back() == ' ' || name.back() == '\0')) name.pop_back();
    const std::string shown = printable(label, 4);
    const auto it = std::find(std::begin(kLabels), std::end(kLabels), name);
    const bool known = it != std::end(kLabels);
    const auto b = static_cast<BinaryBlock>(it - std::begin(kLabels));
    const Record r = read_record(f, lab.end(),
                                 known ? block_name(b) + " (labelled " + quoted(shown) + ")"
                                       : "the block labelled " + quoted(shown));
    pos = r.end();
    if (!known) continue;  // a block gadfly does not read
    if (seen[static_cast<int>(b)])
      bad(f.path(), "a second block labelled " + quoted(shown) + " at byte offset " +
                        std::to_string(lab.begin) + "; expected each block once");
    seen[static_cast<int>(b)] = true;
    if (e.values[static_cast<int>(b)] > 0) place(b, r);  // (an empty block is not written)
  }
  for (BinaryBlock b :
       {BinaryBlock::Pos, BinaryBlock::Vel, BinaryBlock::Id, BinaryBlock::Mass, BinaryBlock::U})
    if (e.values[static_cast<int>(b)] > 0 && !seen[static_cast<int>(b)])
      bad(f.path(), "no block labelled " + quoted(binary_label(b)) + "; " + missing_text(b, h, e));
  return out;
}

// Read one file's header (and its format-2 label) and scan its blocks.
BinaryFile read_file(const std::string& path, int format, RawHeader& header) {
  ScanFile f(path);
  if (f.size() < 4) bad(path, "holds " + std::to_string(f.size()) + " bytes; truncated or empty");
  char sig[8] = {};
  f.read(0, sig, std::min<std::uint64_t>(8, f.size()), "the first record");
  if (f.size() >= 8 && std::memcmp(sig, "\x89HDF\r\n\x1a\n", 8) == 0)
    bad(path, "is an HDF5 file; expected GADGET binary format " + std::to_string(format) +
                  " (ICFormat " + std::to_string(format) + "): set ICFormat 3 for HDF5");
  std::uint32_t first;
  std::memcpy(&first, sig, 4);
  const auto is_header = [](std::uint32_t m) {
    return m == kGadget2HeaderBytes || m == kGadget4HeaderBytes;
  };
  const std::uint32_t want_first = format == 1 ? 0 : kLabelRecordBytes;
  bool ok_native = format == 1 ? is_header(first) : first == want_first;
  bool ok_swapped = format == 1 ? is_header(bswap32(first)) : bswap32(first) == want_first;
  if (!ok_native && !ok_swapped) {
    const bool other_native = format == 1 ? first == kLabelRecordBytes : is_header(first);
    const bool other_swapped =
        format == 1 ? bswap32(first) == kLabelRecordBytes : is_header(bswap32(first));
    const std::string found = "the first record marker is " + std::to_string(first) +
                              " (byte-swapped " + std::to_string(bswap32(first)) + ")";
    if (other_native || other_swapped)
      bad(path, found + ": this is GADGET binary format " + std::to_string(3 - format) +
                    "; expected format " + std::to_string(format) + " (set ICFormat " +
                    std::to_string(3 - format) + ")");
    bad(path, found + "; expected " +
                  (format == 1 ? std::string("256 (GADGET-2 header) or 192 (GADGET-4 header)")
                               : std::string("8 (the 'HEAD' label record)")) +
                  " in either byte order: not a GADGET binary format-" + std::to_string(format) +
                  " file");
  }
  f.swapped = !ok_native;
  std::uint64_t pos = 0;
  if (format == 2) {
    const Record lab = read_record(f, 0, "the header label record");
    char label[4];
    f.read(lab.data, label, 4, "the header label");
    if (std::memcmp(label, "HEAD", 4) != 0)
      bad(path, "the first block is labelled " + quoted(printable(label, 4)) +
                    "; expected 'HEAD' (format 2 starts with the header)");
    pos = lab.end();
  }
  const Record hr = read_record(f, pos, "the header");
  if (!is_header(hr.bytes))
    bad(path, "the header record (byte offset " + std::to_string(pos) + ") holds " +
                  std::to_string(hr.bytes) +
                  " bytes; expected 256 (GADGET-2 header) or 192 (GADGET-4 header with 6 "
                  "types)");
  std::vector<char> h(hr.bytes);
  f.read(hr.data, h.data(), h.size(), "the header");
  header = parse_header(f, h);
  return scan_blocks(f, format, hr.end(), header);
}

std::string type_label(int t) {
  return "[" + std::to_string(t) + "]";
}

// ---- broadcast serialisation ----------------------------------------------------------------

}  // namespace

std::string binary_label(BinaryBlock b) {
  return kLabels[static_cast<int>(b)];
}

std::string binary_label_of_field(const std::string& name) {
  if (name == "Coordinates") return "POS";
  if (name == "Velocities") return "VEL";
  if (name == "ParticleIDs") return "ID";
  if (name == "Masses") return "MASS";
  if (name == "InternalEnergy") return "U";
  if (name == "SmoothingLength") return "HSML";
  return "";
}

BinaryIcSet read_binary_ic_set(const std::string& init_cond_file, int format) {
  // GADGET (GADGET-4 io.cc find_files) tries <InitCondFile>.0 first, with num_files from its
  // header, then <InitCondFile> itself.
  const std::string multi0 = init_cond_file + ".0";
  std::string first;
  if (file_exists(multi0))
    first = multi0;
  else if (file_exists(init_cond_file))
    first = init_cond_file;
  if (first.empty()) {
    std::string msg = "IC file not found: InitCondFile = " + quoted(init_cond_file) + "; tried " +
                      quoted(multi0) + ", " + quoted(init_cond_file) + " (GADGET binary format " +
                      std::to_string(format) + ")";
    for (const char* h5 : {".hdf5", ".0.hdf5"})
      if (file_exists(init_cond_file + h5))
        msg += "; found " + quoted(init_cond_file + h5) + ": HDF5 ICs need ICFormat 3";
    throw InputError(msg);
  }

  BinaryIcSet set;
  set.format = format;
  IcLayout& layout = set.layout;
  IcHeader& hdr = layout.header;
  std::vector<RawHeader> raw(1);
  set.files.push_back(read_file(first, format, raw[0]));
  layout.files.push_back(first);
  set.header_kind = raw[0].kind;
  const int num_files = raw[0].num_files;
  if (num_files > 1) {
    std::string base;
    if (ends_with(first, ".0")) base = first.substr(0, first.size() - 2);
    if (base.empty())
      bad(first, "header num_files = " + std::to_string(num_files) +
                     " but a multi-file set must be named <base>.0 ... <base>." +
                     std::to_string(num_files - 1) + " (InitCondFile = <base>)");
    for (int k = 1; k < num_files; ++k) {
      const std::string path = base + "." + std::to_string(k);
      if (!file_exists(path))
        throw InputError("IC file " + quoted(path) + " not found: " + quoted(first) +
                         " says num_files = " + std::to_string(num_files));
      raw.emplace_back();
      set.files.push_back(read_file(path, format, raw.back()));
      layout.files.push_back(path);
    }
  }
  const RawHeader& r0 = raw[0];
  std::array<std::uint64_t, kNumTypes> sum{};
  for (std::size_t k = 0; k < raw.size(); ++k) {
    const RawHeader& r = raw[k];
    const std::string& path = layout.files[k];
    layout.per_file.push_back(r.npart);
    for (int t = 0; t < kNumTypes; ++t) sum[t] += r.npart[t];
    if (k == 0) continue;
    if (r.kind != r0.kind)
      bad(path, "has a " + r.kind + " header but " + quoted(layout.files[0]) + " a " + r0.kind +
                    " header; expected the same layout in every file of the set");
    if (r.num_files != num_files)
      bad(path, "header num_files = " + std::to_string(r.num_files) + " disagrees with " +
                    std::to_string(num_files) + " in " + quoted(layout.files[0]));
    for (int t = 0; t < kNumTypes; ++t) {
      if (r.mass[t] != r0.mass[t])
        bad(path, "header massarr" + type_label(t) + " = " + fmt(r.mass[t]) + " disagrees with " +
                      fmt(r0.mass[t]) + " in " + quoted(layout.files[0]));
      if (r.total[t] != r0.total[t])
        bad(path, "header npartTotal" + type_label(t) + " = " + std::to_string(r.total[t]) +
                      " disagrees with " + std::to_string(r0.total[t]) + " in " +
                      quoted(layout.files[0]));
    }
  }
  // GADGET (snap_io.cc read_file_header): a single file's own npart are the totals.
  hdr.num_total = num_files > 1 ? r0.total : r0.npart;
  for (int t = 0; t < kNumTypes; ++t)
    if (sum[t] != hdr.num_total[t]) {
      std::ostringstream os;
      os << "header npartTotal" << type_label(t) << " = " << hdr.num_total[t]
         << " but the sum of npart" << type_label(t) << " over " << raw.size() << " file(s) is "
         << sum[t] << "; expected them to agree";
      bad(layout.files[0], os.str());
    }
  std::uint64_t all = 0;
  for (auto n : hdr.num_total) all += n;
  if (all == 0)
    bad(layout.files[0],
        "holds no particles (npart is zero for types 0-5); expected at least one particle");

  for (int t = 0; t < kNumTypes; ++t) hdr.mass_table[t] = r0.mass[t];
  hdr.time = r0.time;
  hdr.redshift = r0.redshift;
  hdr.num_files = num_files;
  hdr.entropy_ics = r0.entropy;
  hdr.flavour = "GADGET";
  hdr.box_source = quoted(layout.files[0]) + " header BoxSize";
  hdr.box_is_scalar = true;
  if (r0.box > 0) hdr.box_sides = Vec3{r0.box, r0.box, r0.box};
  return set;
}

std::string serialize(const BinaryIcSet& set) {
  std::string s;
  put_string(s, serialize(set.layout));
  put(s, set.format);
  put_string(s, set.header_kind);
  put<std::uint64_t>(s, set.files.size());
  for (const BinaryFile& f : set.files) {
    put<char>(s, f.swapped ? 1 : 0);
    for (const BinaryBlockPlace& b : f.blocks) {
      put(s, b.data_offset);
      put(s, b.value_bytes);
    }
  }
  return s;
}

BinaryIcSet deserialize_binary(const std::string& bytes) {
  BinaryIcSet set;
  ByteReader r{bytes};
  set.layout = deserialize(r.get_string());
  set.format = r.get<int>();
  set.header_kind = r.get_string();
  const auto n = static_cast<std::size_t>(r.get<std::uint64_t>());
  set.files.resize(n);
  for (BinaryFile& f : set.files) {
    f.swapped = r.get<char>() != 0;
    for (BinaryBlockPlace& b : f.blocks) {
      b.data_offset = r.get<std::uint64_t>();
      b.value_bytes = r.get<std::uint32_t>();
    }
  }
  return set;
}

std::set<std::string> read_binary_rows(const BinaryIcSet& set, int file, int type,
                                       std::uint64_t row0, std::uint64_t n, std::size_t offset,
                                       particles::ParticleStore& store) {
  const std::string& path = set.layout.files[file];
  const BinaryFile& bf = set.files[file];
  const auto& np = set.layout.per_file[file];
  const auto& mass_table = set.layout.header.mass_table;
  // Rows of earlier types come first in every block (in MASS only those without a table mass).
  std::uint64_t before_all = 0, before_mass = 0;
  for (int t = 0; t < type; ++t) {
    before_all += np[t];
    if (mass_table[t] == 0) before_mass += np[t];
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) bad(path, "cannot be opened for reading");
  std::vector<char> buf;
  // Call sink(value index within the rows, raw value pointer, width) for rows*comps values.
  auto read_block = [&](BinaryBlock b, std::uint64_t first_row, int comps, auto&& sink) {
    const BinaryBlockPlace& pl = bf.blocks[static_cast<int>(b)];
    const std::uint64_t w = pl.value_bytes;
    const std::uint64_t total = n * comps;
    for (std::uint64_t done = 0; done < total;) {
      const std::uint64_t k = std::min<std::uint64_t>(kChunkValues, total - done);
      const std::uint64_t at = pl.data_offset + (first_row * comps + done) * w;
      buf.resize(k * w);
      in.seekg(static_cast<std::streamoff>(at));
      in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
      if (!in)
        bad(path, "reading " + block_name(b) + " at byte offset " + std::to_string(at) +
                      " failed (" + std::to_string(buf.size()) +
                      " bytes expected); did the file change while it was read?");
      for (std::uint64_t j = 0; j < k; ++j) {
        char* v = buf.data() + j * w;
        if (bf.swapped) reverse_bytes(v, w);
        sink(done + j, v, w);
      }
      done += k;
    }
  };
  auto as_double = [](const char* v, std::uint64_t w) {
    if (w == 4) {
      float f;
      std::memcpy(&f, v, 4);
      return static_cast<double>(f);
    }
    double d;
    std::memcpy(&d, v, 8);
    return d;
  };
  std::set<std::string> read;
  read_block(BinaryBlock::Pos, before_all + row0, 3, [&](std::uint64_t i, const char* v, auto w) {
    store.pos[offset + i / 3][i % 3] = as_double(v, w);
  });
  read.insert("Coordinates");
  read_block(BinaryBlock::Vel, before_all + row0, 3, [&](std::uint64_t i, const char* v, auto w) {
    store.vel[offset + i / 3][i % 3] = as_double(v, w);
  });
  read.insert("Velocities");
  read_block(BinaryBlock::Id, before_all + row0, 1, [&](std::uint64_t i, const char* v, auto w) {
    if (w == 4) {
      std::uint32_t id;
      std::memcpy(&id, v, 4);
      store.id[offset + i] = id;
    } else {
      std::uint64_t id;
      std::memcpy(&id, v, 8);
      store.id[offset + i] = id;
    }
  });
  read.insert("ParticleIDs");
  if (mass_table[type] == 0) {
    read_block(
        BinaryBlock::Mass, before_mass + row0, 1,
        [&](std::uint64_t i, const char* v, auto w) { store.mass[offset + i] = as_double(v, w); });
    read.insert("Masses");
  }
  if (type == 0) {
    read_block(BinaryBlock::U, row0, 1, [&](std::uint64_t i, const char* v, auto w) {
      store.u[offset + i] = as_double(v, w);
    });
    read.insert("InternalEnergy");
    if (bf.blocks[static_cast<int>(BinaryBlock::Hsml)].value_bytes != 0) {
      read_block(BinaryBlock::Hsml, row0, 1, [&](std::uint64_t i, const char* v, auto w) {
        store.hsml[offset + i] = as_double(v, w);
      });
      read.insert("SmoothingLength");
    }
  }
  return read;
}

}  // namespace gadfly::io::detail
